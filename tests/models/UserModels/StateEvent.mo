within UserModels;
model StateEvent "A state event: the slope changes when x crosses 1"
  Real x(start = 0, fixed = true);
equation
  der(x) = if x < 1 then 1 else 0.1 "x(2) = 1.1";
  annotation(experiment(StopTime = 2, Interval = 0.01));
end StateEvent;
