within UserModels;
model SampleTrigger "A sample() stored in a Boolean and used as a when-condition (as Blocks.Interfaces.DiscreteBlock's sampleTrigger)"
  parameter Integer ns = 10;
  Real u = time;
  Real buf[ns](start = zeros(ns), each fixed = true);
  Integer iTick(start = 0, fixed = true);
  Boolean trig = sample(0.04, 0.05);
algorithm
  when {trig} then
    iTick := pre(iTick) + 1;
    if iTick <= ns then
      buf[iTick] := u;
    end if;
  end when;
  annotation(experiment(StopTime = 1, Interval = 0.01));
end SampleTrigger;
