within ExporterTests;
model SwitchedDecay "x' = -rate*x, with rate, a parameter and the start of x chosen by a Boolean record parameter"
  parameter SwitchParameters par "Switch and the rate it selects";
  parameter Real gain(unit = "1") = if par.fast then 10 else 1 "Output gain (derived from par.fast)";
  Real x(start = if par.fast then 2 else 1, fixed = true) "State";
  output Real y "gain*x";
equation
  der(x) = -par.rate*x;
  y = gain*x;
  annotation(experiment(StopTime = 1, Interval = 0.01, Tolerance = 1e-10));
end SwitchedDecay;
