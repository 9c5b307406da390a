within UserModels;
model Pendulum "Index-3 pendulum in Cartesian coordinates (needs index reduction)"
  parameter Real L = 1;
  parameter Real g = 9.81;
  parameter Real phi0 = 0.5 "Start angle";
  Real x(start = L * sin(phi0), fixed = true);
  Real y(start = -L * cos(phi0));
  Real vx(start = 0, fixed = true);
  Real vy(start = 0);
  Real F "Rod force per mass and length";
equation
  der(x) = vx;
  der(y) = vy;
  der(vx) = -F * x;
  der(vy) = -F * y - g;
  x ^ 2 + y ^ 2 = L ^ 2;
  annotation(experiment(StopTime = 1, Interval = 0.01));
end Pendulum;
