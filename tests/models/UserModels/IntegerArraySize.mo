within UserModels;
model IntegerArraySize "An Integer parameter that fixes the size of arrays, of a for loop and of a reduction"
  parameter Integer n = 4 "Number of elements";
  Real x[n] = {k * time for k in 1:n};
  Real s = sum(x) "n (n + 1) / 2 t";
  Real w[n](each start = 1, each fixed = true);
equation
  for k in 1:n loop
    der(w[k]) = -k * w[k];
  end for;
  annotation(experiment(StopTime = 1, Interval = 0.01));
end IntegerArraySize;
