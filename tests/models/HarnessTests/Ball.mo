within HarnessTests;
model Ball "A bouncing ball whose height, velocity and bounce count are outputs; h and v start exact"
  parameter Real e(unit = "1", min = 0, max = 1) = 0.8 "Coefficient of restitution";
  parameter Real g(unit = "m/s2") = 9.81 "Gravity";
  output Real h(unit = "m", start = 1, fixed = true) "Height";
  output Real v(unit = "m/s", start = 0, fixed = true) "Velocity";
  output Integer bounces(start = 0, fixed = true) "Number of bounces so far";
  output Boolean rising "True while the ball goes up";
equation
  der(h) = v;
  der(v) = -g;
  rising = v > 0;
  when h < 0 then
    reinit(v, -e*pre(v));
    bounces = pre(bounces) + 1;
  end when;
  annotation(experiment(StartTime = 0, StopTime = 2, Interval = 0.01));
end Ball;
