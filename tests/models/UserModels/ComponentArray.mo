within UserModels;
model ComponentArray "An array of blocks with element-wise modifiers, read with lag[i].y"
  Blocks.Lag lag[3](T = {1, 2, 4});
  output Real y[3];
  output Real ylast = lag[end].y;
equation
  for i in 1:3 loop
    lag[i].u = 1;
    y[i] = lag[i].y;
  end for;
  annotation(experiment(StopTime = 2, Interval = 0.01));
end ComponentArray;
