within ExporterTests;
model HarmonicOscillator "x'' = -w^2 x: x = x0 cos(w t)"
  parameter OscillatorParameters p(f = 0.25) "Oscillator data (modified: f = 0.25 Hz)";
  parameter Real w(unit = "rad/s") = 2 * 3.14159265358979323846 * p.f "Angular frequency";
  output Real x(unit = "m", start = 1, fixed = true) "Position";
  output Real v(unit = "m/s", start = 0, fixed = true) "Velocity";
equation
  der(x) = v;
  der(v) = -w ^ 2 * x;
  annotation(experiment(StopTime = 4, Interval = 0.01, Tolerance = 1e-10));
end HarmonicOscillator;
