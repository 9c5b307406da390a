within UserModels;
model ArrayFunction "A function with an unsized array input and an array output"
  function normalize
    input Real v[:];
    output Real w[size(v, 1)];
  protected
    Real n;
  algorithm
    n := sqrt(v * v);
    for i in 1:size(v, 1) loop
      w[i] := v[i] / n;
    end for;
  end normalize;
  Real u[3] = normalize({1, 2, 2 + time});
  annotation(experiment(StopTime = 1, Interval = 0.01));
end ArrayFunction;
