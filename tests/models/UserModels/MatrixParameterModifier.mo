within UserModels;
model MatrixParameterModifier "A matrix and a vector parameter of a component, modified from outside"
  Blocks.LinearSystem sys(n = 2, A = [-1, 0; 0, -2], x0 = {1, 3});
  output Real y = sys.x[1] + sys.x[2];
  annotation(experiment(StopTime = 2, Interval = 0.01));
end MatrixParameterModifier;
