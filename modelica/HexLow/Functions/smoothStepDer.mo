within HexLow.Functions;
function smoothStepDer "First derivative of smoothStep with respect to s (zero outside [0, 1])"
  input Real s "Normalised time";
  output Real y "30 c^2 (1 - c)^2 with c = s clamped to [0, 1]";
protected
  Real c "s clamped to [0, 1]";
algorithm
  c := min(max(s, 0), 1);
  y := 30*c*c*(1 - c)*(1 - c);
end smoothStepDer;
