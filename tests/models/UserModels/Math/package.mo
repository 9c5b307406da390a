within UserModels;
package Math "Modelica.Math-style functions, declared locally"
end Math;
