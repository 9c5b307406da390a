within ExporterTests;
model BouncingBall "when h < 0: reinit(v, -e*pre(v)), a bounce counter and the time of the last bounce"
  parameter Real e(unit = "1", min = 0, max = 1) = 0.8 "Coefficient of restitution";
  parameter Real g(unit = "m/s2") = 9.81 "Gravity";
  Real h(unit = "m", start = 1, fixed = true) "Height";
  Real v(unit = "m/s", start = 0, fixed = true) "Velocity";
  Integer bounces(start = 0, fixed = true) "Number of bounces so far";
  discrete Real tBounce(unit = "s", start = 0, fixed = true) "Time of the last bounce";
equation
  der(h) = v;
  der(v) = -g;
  when h < 0 then
    reinit(v, -e*pre(v));
    bounces = pre(bounces) + 1;
    tBounce = time;
  end when;
  annotation(experiment(StopTime = 3, Interval = 0.01, Tolerance = 1e-8));
end BouncingBall;
