within UserModels;
model EndSubscript "end in subscripts: xs[end], M[end, end - 1], of arrays and of a state vector"
  parameter Real xs[4] = {1, 2, 3, 4};
  parameter Real M[2, 3] = [1, 2, 3; 4, 5, 6];
  Real x[3](start = {1, 2, 3}, each fixed = true);
  output Real y "xs[end] + M[end, end - 1] = 4 + 5";
  output Real z "x[end] = 3 exp(-t)";
equation
  der(x) = -x;
  y = xs[end] + M[end, end - 1];
  z = x[end];
  annotation(experiment(StopTime = 1, Interval = 0.01));
end EndSubscript;
