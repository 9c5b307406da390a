within ExporterTests;
model ConstantModifier "Constants in the modifiers of an extends clause, imported and qualified"
  import ExporterTests.Constants.D2R;
  extends ExporterTests.ConstantBindings(w = 0.5*Constants.pi, c = {1, 2.8*D2R, 3});
end ConstantModifier;
