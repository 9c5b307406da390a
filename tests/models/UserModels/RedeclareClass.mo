within UserModels;
model RedeclareClass "A replaceable model class redeclared: redeclare model G = Square(c = 5)"
  model Plant
    replaceable model G = Blocks.Linear(c = 1) constrainedby Blocks.PartialStatic;
    G g;
    output Real z;
  equation
    g.u = 2;
    z = g.z;
  end Plant;
  Plant p(redeclare model G = Blocks.Square(c = 5)) "z = 5 * 2^2 = 20";
  output Real z = p.z;
  annotation(experiment(StopTime = 1, Interval = 0.01));
end RedeclareClass;
