within UserModels;
model InitialWhen "when initial(): remember a start value"
  parameter Real a = 2;
  Real x(start = 3, fixed = true);
  discrete Real x0(start = 0, fixed = true);
equation
  der(x) = -a * x;
  when initial() then
    x0 = 2 * x;
  end when;
  annotation(experiment(StopTime = 1, Interval = 0.01));
end InitialWhen;
