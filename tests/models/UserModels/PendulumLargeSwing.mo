within UserModels;
model PendulumLargeSwing "The index-3 pendulum released at 74 degrees: it needs both state sets, in turn"
  extends Pendulum(phi0 = 1.3);
  annotation(experiment(StopTime = 2, Interval = 0.01));
end PendulumLargeSwing;
