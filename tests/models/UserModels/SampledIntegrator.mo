within UserModels;
model SampledIntegrator "A discrete integrator: when sample(0, Ts) then xd = pre(xd) + Ts u"
  parameter Real Ts = 0.25;
  Real u = time;
  discrete Real xd(start = 0, fixed = true);
  Integer ticks(start = 0, fixed = true);
equation
  when sample(0, Ts) then
    xd = pre(xd) + Ts * u;
    ticks = pre(ticks) + 1;
  end when;
  annotation(experiment(StopTime = 1.1, Interval = 0.01));
end SampledIntegrator;
