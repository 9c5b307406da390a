within ExporterTests;
model ArrayModel "Linear system x' = A x + b u, written with a for loop and a matrix-vector product"
  parameter Real A[3, 3] = {{-1, 2, 0}, {-2, -1, 0}, {0, 0, -3}} "System matrix";
  parameter Real b[3] = {0, 1, 1} "Input vector";
  parameter Real u(unit = "1") = 0.5 "Constant input";
  Real x[3](each start = 1, each fixed = true) "State vector";
  Real Ax[3] "A x";
  output Real y(unit = "1") "Sum of the states";
equation
  Ax = A * x;
  for i in 1:3 loop
    der(x[i]) = Ax[i] + b[i] * u;
  end for;
  y = x[1] + x[2] + x[3];
  annotation(experiment(StopTime = 2, Interval = 0.01, Tolerance = 1e-10));
end ArrayModel;
