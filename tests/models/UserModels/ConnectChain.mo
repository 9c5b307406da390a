within UserModels;
model ConnectChain "A block diagram: constant -> lag -> gain -> lag, plus a feedthrough sum"
  Blocks.Constant step(k = 2);
  Blocks.Lag lag1(T = 0.5);
  Blocks.Gain gain(k = 3);
  Blocks.Lag lag2(T = 1);
  Blocks.Add add(k1 = 1, k2 = -1);
  Blocks.RealOutput y;
equation
  connect(step.y, lag1.u);
  connect(lag1.y, gain.u);
  connect(gain.y, lag2.u);
  connect(lag2.y, add.u1);
  connect(step.y, add.u2);
  connect(add.y, y);
  annotation(experiment(StopTime = 2, Interval = 0.01));
end ConnectChain;
