within UserModels.Blocks;
model LinearSystem "x' = A x with a matrix parameter"
  parameter Integer n = 2;
  parameter Real A[n, n] = identity(n);
  parameter Real x0[n] = ones(n);
  Real x[n](start = x0, each fixed = true);
equation
  der(x) = A * x;
end LinearSystem;
