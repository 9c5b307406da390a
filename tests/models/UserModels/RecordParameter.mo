within UserModels;
model RecordParameter "A record parameter with a modifier, its fields used in equations"
  parameter Blocks.Gains gains(kp = 2, ki = 0.5);
  Real e = 1 - 0.5 * time;
  Real I(start = 0, fixed = true);
  output Real u;
equation
  der(I) = e;
  u = gains.kp * e + gains.ki * I;
  annotation(experiment(StopTime = 1, Interval = 0.01));
end RecordParameter;
