within UserModels;
model ArrayReductions "sum, fill, zeros, ones, identity, transpose, diagonal, ndims, size"
  parameter Real v[3] = {1, 2, 3};
  parameter Real B[2, 3] = [1, 2, 3; 4, 5, 6];
  Real x[3](start = zeros(3), each fixed = true);
  Real D[3, 3] = diagonal(v);
  Real I3[3, 3] = identity(3);
  Real Bt[3, 2] = transpose(B);
  Real f[3] = fill(2, 3);
  output Real s1 = sum(v) "6";
  output Real s2 = sum(D * x) "sum(v .* x)";
  output Real s3 = sum(Bt) + sum(I3) + sum(f) + ndims(B) + size(B, 2) "21 + 3 + 6 + 2 + 3 = 35";
equation
  der(x) = ones(3);
  annotation(experiment(StopTime = 1, Interval = 0.01));
end ArrayReductions;
