within ExporterTests;
model StateEvent "der(x) = if x < 1 then 1 else 0.1 from x = 0: x reaches 1 at t = 1, x(2) = 1.1"
  Real x(start = 0, fixed = true) "State with a kink in its slope at x = 1";
equation
  der(x) = if x < 1 then 1 else 0.1;
  annotation(experiment(StopTime = 2, Interval = 0.01, Tolerance = 1e-8));
end StateEvent;
