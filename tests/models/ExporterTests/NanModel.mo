within ExporterTests;
model NanModel "x' = 1, y = sqrt(1 - x): NaN once x passes 1 (for the misuse tests)"
  Real x(start = 0, fixed = true) "Grows at 1/s";
  output Real y "Becomes NaN at t > 1";
equation
  der(x) = 1;
  y = sqrt(1 - x);
  annotation(experiment(StopTime = 2, Interval = 0.01));
end NanModel;
