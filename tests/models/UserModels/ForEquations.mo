within UserModels;
model ForEquations "An array of states decaying at rates 1..n, written with a for equation"
  parameter Integer n = 4;
  Real x[n](each start = 1, each fixed = true);
  output Real total;
equation
  for i in 1:n loop
    der(x[i]) = -i * x[i];
  end for;
  total = sum(x);
  annotation(experiment(StopTime = 1, Interval = 0.01));
end ForEquations;
