within ExporterTests;
block Gain "y = k u: direct feedthrough"
  extends Interfaces.SISO(u(start = 0));
  parameter Real k(unit = "1") = 1 "Gain";
equation
  y = k * u;
  annotation(experiment(StopTime = 1, Interval = 0.01));
end Gain;
