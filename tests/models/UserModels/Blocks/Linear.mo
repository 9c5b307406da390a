within UserModels.Blocks;
model Linear "z = c u"
  extends PartialStatic;
equation
  z = c * u;
end Linear;
