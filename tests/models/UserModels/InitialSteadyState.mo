within UserModels;
model InitialSteadyState "Start in steady state: initial equation der(x) = 0"
  Real u = 2 + time;
  Real x;
initial equation
  der(x) = 0;
equation
  der(x) = u - x "x = t + 1 + exp(-t)";
  annotation(experiment(StopTime = 1, Interval = 0.01));
end InitialSteadyState;
