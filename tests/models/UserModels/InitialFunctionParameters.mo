within UserModels;
model InitialFunctionParameters "fixed = false parameters from functions returning arrays, then a steady start"
  function coefficients "{1, 2, ..., n}"
    input Integer n;
    output Real c[n];
  algorithm
    for i in 1:n loop
      c[i] := i;
    end for;
  end coefficients;
  function scaled "f c, and its sum"
    input Real c[:];
    input Real f;
    output Real r[size(c, 1)];
    output Real s;
  algorithm
    r := f * c;
    s := sum(r);
  end scaled;
  parameter Integer n = 2;
  parameter Real c[n](each fixed = false);
  parameter Real r[n](each fixed = false) "{0.5, 1}";
  parameter Real s(fixed = false) "1.5";
  Real x[n];
initial equation
  (r, s) = scaled(c, 0.5);
  c = coefficients(n);
  der(x) = zeros(n);
equation
  for i in 1:n loop
    der(x[i]) = r[i] * (1 + s * time - x[i]);
  end for;
  annotation(experiment(StopTime = 1, Interval = 0.01));
end InitialFunctionParameters;
