within ExporterTests;
model ConstantBindings "Parameters bound to expressions of literals and constants stay settable parameters"
  import ExporterTests.Constants.pi;
  parameter Real w(unit = "rad/s") = 0.02*pi "Bound to a constant times a literal";
  parameter Real third = 1/3 "Bound to a quotient of literals";
  parameter Real half = sqrt(3)/2 "Bound to a built-in function of a literal";
  parameter Real heading(unit = "rad") = 2.8*Constants.D2R "Bound to a constant of a constant, qualified";
  parameter Real c[3] = {-1, -2/3, 2*pi} "Elements bound to expressions of literals";
  parameter Real twice = 2*w "Bound to another parameter: a calculated parameter";
  output Real y = sin(w*time) + third + half + heading + c[2] + c[3] + twice;
  annotation(experiment(StopTime = 1, Interval = 0.1));
end ConstantBindings;
