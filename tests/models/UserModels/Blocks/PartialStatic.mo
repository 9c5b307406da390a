within UserModels.Blocks;
partial model PartialStatic "z = f(u), with a coefficient c"
  parameter Real c = 1;
  input Real u;
  output Real z;
end PartialStatic;
