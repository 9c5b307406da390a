within UserModels;
model EdgeAndChange "edge() records when a switch closes, change() counts its transitions"
  Boolean b = time > 0.5;
  Boolean c = time > 0.3 and time < 0.7;
  discrete Real tOn(start = -1, fixed = true);
  Integer n(start = 0, fixed = true);
equation
  when edge(b) then
    tOn = time;
  end when;
  when change(c) then
    n = pre(n) + 1;
  end when;
  annotation(experiment(StopTime = 1, Interval = 0.01));
end EdgeAndChange;
