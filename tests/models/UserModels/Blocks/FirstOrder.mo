within UserModels.Blocks;
block FirstOrder "First-order lag T y' = k u - y"
  extends SISO;
  parameter Real k = 1 "Gain";
  parameter Real T = 1 "Time constant";
  parameter Real y_start = 0 "Initial output";
initial equation
  y = y_start;
equation
  T * der(y) = k * u - y;
end FirstOrder;
