within UserModels.Blocks;
block Add "y = k1 u1 + k2 u2"
  parameter Real k1 = 1;
  parameter Real k2 = 1;
  RealInput u1;
  RealInput u2;
  RealOutput y;
equation
  y = k1 * u1 + k2 * u2;
end Add;
