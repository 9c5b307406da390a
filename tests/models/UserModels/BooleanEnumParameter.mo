within UserModels;
model BooleanEnumParameter "A Boolean and an enumeration parameter choosing the dynamics"
  parameter Boolean useOffset = true;
  parameter Blocks.Mode mode = Blocks.Mode.Fast;
  Real x(start = 1, fixed = true);
  output Real y;
equation
  der(x) = if mode == Blocks.Mode.Fast then -3 * x else -x;
  y = x + (if useOffset then 1 else 0);
  annotation(experiment(StopTime = 1, Interval = 0.01));
end BooleanEnumParameter;
