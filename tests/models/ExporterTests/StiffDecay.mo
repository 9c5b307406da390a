within ExporterTests;
model StiffDecay "x' = -k sqrt(x)^2, y = sqrt(x): an RK4 stage turns x negative when k h > 2"
  parameter Real k(unit = "1/s") = 30 "Decay rate";
  Real x(start = 1, fixed = true) "Decaying state";
  output Real y "sqrt(x): not finite once a stage overshoots";
equation
  der(x) = -k * y * y;
  y = sqrt(x);
  annotation(experiment(StopTime = 1, Interval = 0.01));
end StiffDecay;
