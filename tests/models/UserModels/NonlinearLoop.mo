within UserModels;
model NonlinearLoop "A nonlinear implicit equation: y + exp(y) = 1 + time, and a coupled pair"
  Real y(start = 0);
  Real p(start = 1);
  Real q(start = 1);
equation
  y + exp(y) = 1 + time;
  p * q = 2 + time;
  p - q = 1;
  annotation(experiment(StopTime = 1, Interval = 0.01));
end NonlinearLoop;
