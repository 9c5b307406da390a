within UserModels;
model FixedFalseParameter "A parameter computed at initialisation: parameter Real k(fixed = false)"
  parameter Real x0 = 2;
  parameter Real target = 6;
  parameter Real k(fixed = false, start = 1) "k x0 = target, so k = 3";
  Real x(start = x0, fixed = true);
initial equation
  k * x0 = target;
equation
  der(x) = -k * x;
  annotation(experiment(StopTime = 1, Interval = 0.01));
end FixedFalseParameter;
