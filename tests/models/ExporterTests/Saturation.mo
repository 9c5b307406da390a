within ExporterTests;
block Saturation "Limiter on a sine: y = clamp(A sin(w t)); z integrates y"
  parameter Real A(unit = "1") = 2 "Amplitude of the sine";
  parameter Real w(unit = "rad/s") = 3 "Angular frequency of the sine";
  parameter Real uMax(unit = "1") = 1 "Upper limit";
  parameter Real uMin(unit = "1") = -uMax "Lower limit";
  output Real u(unit = "1") "Sine";
  output Real y(unit = "1") "Limited sine";
  output Real z(unit = "s", start = 0, fixed = true) "Integral of y";
equation
  assert(uMax >= uMin, "Saturation: uMax must not be below uMin");
  u = A * sin(w * time);
  y = Functions.limit(u, uMin, uMax);
  der(z) = y;
  annotation(experiment(StopTime = 3, Interval = 0.01, Tolerance = 1e-10));
end Saturation;
