within UserModels;
model AlgorithmSection "An algorithm section in a model, with a for loop accumulating a sum"
  parameter Integer n = 5;
  Real s "sum_{k=1..n} k time";
  Real x(start = 0, fixed = true);
algorithm
  s := 0;
  for k in 1:n loop
    s := s + k * time;
  end for;
equation
  der(x) = s;
  annotation(experiment(StopTime = 1, Interval = 0.01));
end AlgorithmSection;
