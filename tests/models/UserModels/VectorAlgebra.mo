within UserModels;
model VectorAlgebra "cross, skew, outerProduct, cat and element-wise products"
  Real a[3] = {1, time, 2};
  parameter Real b[3] = {0, 1, 3};
  output Real c[3] = cross(a, b) "{3 time - 2, -3, 1}";
  output Real d[3] = skew(a) * b "= cross(a, b)";
  output Real P[3, 3] = outerProduct(a, b);
  output Real q[6] = cat(1, a, b);
  output Real e = a * b "scalar product: time + 6";
  output Real f[3] = a .* b;
  annotation(experiment(StopTime = 1, Interval = 0.01));
end VectorAlgebra;
