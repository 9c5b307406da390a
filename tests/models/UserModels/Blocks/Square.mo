within UserModels.Blocks;
model Square "z = c u^2"
  extends PartialStatic;
equation
  z = c * u ^ 2;
end Square;
