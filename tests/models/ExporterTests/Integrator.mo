within ExporterTests;
block Integrator "y' = k u, y(0) = y0: two of them in feedback make an oscillator"
  extends Interfaces.SISO(u(start = 0), y(start = y0, fixed = true));
  parameter Real k(unit = "1/s") = 1 "Gain";
  parameter Real y0(unit = "1") = 0 "Initial output";
equation
  der(y) = k * u;
  annotation(experiment(StopTime = 1, Interval = 0.01));
end Integrator;
