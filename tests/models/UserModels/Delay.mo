within UserModels;
model Delay "A transport delay of a time signal"
  Real u = sin(time);
  output Real y = delay(u, 0.5, 1.0);
  annotation(experiment(StopTime = 2, Interval = 0.01));
end Delay;
