within UserModels.Blocks;
block Constant "Constant output"
  parameter Real k = 1 "Value";
  RealOutput y "Output";
equation
  y = k;
end Constant;
