within UserModels;
model LinearLoop "A linear algebraic loop of two unknowns, feeding a state"
  Real a;
  Real b;
  Real z(start = 0, fixed = true);
equation
  a + 2 * b = 3 * time;
  2 * a - b = 1 "a = (3t + 2)/5, b = (6t - 1)/5";
  der(z) = a;
  annotation(experiment(StopTime = 1, Interval = 0.01));
end LinearLoop;
