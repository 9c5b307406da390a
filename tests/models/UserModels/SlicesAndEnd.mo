within UserModels;
model SlicesAndEnd "end in subscripts, ranges and slices of a matrix"
  parameter Real xs[4] = {1, 2, 3, 4};
  parameter Real M[2, 3] = [1, 2, 3; 4, 5, 6];
  Real c[2] "Second column of M";
  Real z(start = 0, fixed = true);
  output Real y "xs[end] + sum of xs[2:3] + c[end]";
equation
  c = M[:, 2];
  der(z) = xs[end] - xs[1];
  y = xs[end] + sum(xs[2:3]) + c[end] + M[end, end] * z;
  annotation(experiment(StopTime = 1, Interval = 0.01));
end SlicesAndEnd;
