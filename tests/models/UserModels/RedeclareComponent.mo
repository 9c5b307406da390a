within UserModels;
model RedeclareComponent "A replaceable component redeclared with another model"
  model Plant
    replaceable Blocks.Linear g(c = 2) constrainedby Blocks.PartialStatic;
    Real u = 1 + time;
    output Real z;
  equation
    g.u = u;
    z = g.z;
  end Plant;
  Plant p(redeclare Blocks.Square g(c = 3)) "z = 3 (1 + t)^2, not 2 (1 + t)";
  output Real z = p.z;
  annotation(experiment(StopTime = 1, Interval = 0.01));
end RedeclareComponent;
