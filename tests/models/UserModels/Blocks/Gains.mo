within UserModels.Blocks;
record Gains "Controller gains"
  parameter Real kp = 1;
  parameter Real ki = 0;
end Gains;
