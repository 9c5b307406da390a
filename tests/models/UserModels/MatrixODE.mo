within UserModels;
model MatrixODE "Rotation x' = A x with a matrix literal"
  parameter Real w = 2 "Angular frequency";
  parameter Real A[2, 2] = [0, w; -w, 0];
  Real x[2](start = {1, 0}, each fixed = true);
equation
  der(x) = A * x;
  annotation(experiment(StopTime = 2, Interval = 0.01));
end MatrixODE;
