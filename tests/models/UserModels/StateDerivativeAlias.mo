within UserModels;
model StateDerivativeAlias "A variable that is minus a state and, by another equation, its derivative"
  Real y(start = 1, fixed = true) "exp(-t)";
  Real w "-exp(-t)";
equation
  w = -y;
  der(y) = w;
  annotation(experiment(StopTime = 1, Interval = 0.01));
end StateDerivativeAlias;
