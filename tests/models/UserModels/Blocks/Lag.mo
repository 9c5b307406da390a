within UserModels.Blocks;
block Lag "First-order lag with a start value, no initial equation"
  extends SISO;
  parameter Real T = 1 "Time constant";
  Real x(start = 0, fixed = true) "State";
equation
  der(x) = (u - x) / T;
  y = x;
end Lag;
