within ExporterTests;
record SwitchParameters "A record whose Boolean switch selects the values of the others"
  parameter Boolean fast = false "= true, if the fast decay rate is used";
  parameter Real rate(unit = "1/s", min = 0) = if fast then 2 else 0.5 "Decay rate (derived from fast)";
end SwitchParameters;
