within UserModels;
model AlgorithmWhile "A while loop in a model's algorithm section: Newton's method for sqrt(a + time)"
  parameter Real a = 2 "Radicand at time 0";
  Real r "sqrt(a + time)";
  Integer iterations "Newton steps taken";
  Real x(start = 0, fixed = true) "Integral of r";
algorithm
  r := 1;
  iterations := 0;
  while abs(r * r - (a + time)) > 1e-13 * (a + time) loop
    r := (r + (a + time) / r) / 2;
    iterations := iterations + 1;
  end while;
equation
  der(x) = r;
  annotation(experiment(StopTime = 1, Interval = 0.01));
end AlgorithmWhile;
