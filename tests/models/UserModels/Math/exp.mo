within UserModels.Math;
function exp "Exponential, as Modelica.Math.exp"
  input Real u;
  output Real y;
external "builtin" y = exp(u);
end exp;
