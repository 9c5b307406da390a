within UserModels.Math;
function sin "Sine, as Modelica.Math.sin"
  input Real u;
  output Real y;
external "builtin" y = sin(u);
end sin;
