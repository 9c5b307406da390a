within UserModels.Blocks;
block Gain "y = k u"
  extends SISO;
  parameter Real k = 1 "Gain";
equation
  y = k * u;
end Gain;
