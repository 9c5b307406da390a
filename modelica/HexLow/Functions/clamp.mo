within HexLow.Functions;
function clamp "Limit u to [lower, upper]"
  input Real u "Input";
  input Real lower "Lower limit";
  input Real upper "Upper limit (>= lower)";
  output Real y "u limited to [lower, upper]";
algorithm
  y := min(max(u, lower), upper);
  annotation(Documentation(info="<html><p>min/max rather than if-statements, so that it inlines
without event-generating relations.</p></html>"));
end clamp;
