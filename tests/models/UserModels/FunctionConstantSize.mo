within UserModels;
model FunctionConstantSize "A function whose input is sized by its own protected constant (as SpacePhasors.Functions.activePower)"
  function weighted
    input Real v[m];
    output Real p;
  protected
    constant Integer m = 3;
    constant Real w[m] = {1, 2, 3};
    constant Real scale = 2 / m;
  algorithm
    p := 0;
    for k in 1:m loop
      p := p + w[k] * v[k];
    end for;
    p := scale * p;
  end weighted;
  Real y = weighted({1, 2, time});
  annotation(experiment(StopTime = 1, Interval = 0.01));
end FunctionConstantSize;
