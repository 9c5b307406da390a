within UserModels;
model IntegerParameter "An Integer parameter used as a subscript and as a factor"
  parameter Integer k(min = 1, max = 3) = 2 "Which rate to use";
  parameter Real rates[3] = {1, 2, 3};
  Real x(start = 1, fixed = true);
equation
  der(x) = -rates[k] * x;
  annotation(experiment(StopTime = 1, Interval = 0.01));
end IntegerParameter;
