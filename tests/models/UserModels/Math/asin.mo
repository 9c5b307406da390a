within UserModels.Math;
function asin "Inverse sine, as Modelica.Math.asin"
  input Real u;
  output Real y;
external "builtin" y = asin(u);
end asin;
