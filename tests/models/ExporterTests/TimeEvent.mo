within ExporterTests;
model TimeEvent "A relation on time is a time event: x = max(time - tOn, 0), x(1) = 0.5"
  parameter Real tOn(unit = "s") = 0.5 "Time at which the ramp starts";
  Real x(start = 0, fixed = true) "Ramp from tOn";
equation
  der(x) = if time >= tOn then 1 else 0;
  annotation(experiment(StopTime = 1, Interval = 0.01, Tolerance = 1e-8));
end TimeEvent;
