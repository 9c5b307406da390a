within HexLow.Functions;
function smoothStepDer2 "Second derivative of smoothStep with respect to s (zero outside [0, 1])"
  input Real s "Normalised time";
  output Real y "60 c (1 - c) (1 - 2 c) with c = s clamped to [0, 1]";
protected
  Real c "s clamped to [0, 1]";
algorithm
  c := min(max(s, 0), 1);
  y := 60*c*(1 - c)*(1 - 2*c);
end smoothStepDer2;
