within ExporterTests;
block FirstOrder "First-order lag y = k/(T s + 1) u, written with algebraic equations out of order"
  extends Interfaces.SISO(u(start = 2));
  parameter Real k(unit = "1") = 1.5 "Gain";
  parameter Real T(unit = "s", min = 1e-6) = 0.4 "Time constant";
  Real e "Error k u - x";
  Real x(start = 0, fixed = true) "State";
equation
  y = x;
  der(x) = e / T;
  e = k * u - x;
  annotation(experiment(StopTime = 2, Interval = 0.01, Tolerance = 1e-10));
end FirstOrder;
