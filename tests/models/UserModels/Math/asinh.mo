within UserModels.Math;
function asinh "Inverse hyperbolic sine, written as an algorithm (as in Modelica.Math)"
  input Real u;
  output Real y;
algorithm
  y := log(u + sqrt(u * u + 1));
end asinh;
