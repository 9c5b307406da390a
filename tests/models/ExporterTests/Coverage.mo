within ExporterTests;
model Coverage "Built-ins, if-expressions, Integer and Boolean parameters, in one algebraic model"
  parameter Integer n(min = 0, max = 10) = 3 "An integer parameter";
  parameter Boolean useSqrt = true "= true, if s uses sqrt";
  parameter Real c(unit = "1", min = -1, max = 1) = 0.5 "Argument of the inverse trigonometric functions";
  input Real u(unit = "1", start = 0.3) "Input";
  output Real a(unit = "1") "min/max/abs/sign";
  output Real s(unit = "1") "sqrt or exp, chosen by useSqrt";
  output Real t(unit = "1") "Trigonometric";
  output Real r(unit = "1") "Inverse trigonometric";
  output Real q(unit = "1") "noEvent and smooth if-expression";
  output Boolean positive "= true, if u > 0";
equation
  q = smooth(1, noEvent(if u > 0 then u ^ 2 else -u ^ 2)) + n;
  a = min(u, 0.2) + max(u, -0.1) + abs(u - 1) + sign(u);
  s = if useSqrt then sqrt(abs(u) + 1) else exp(u);
  t = sin(u) + cos(u) + tan(u) + sinh(u) + cosh(u) + tanh(u) + exp(u) + log(abs(u) + 2);
  r = asin(c) + acos(c) + atan(c) + atan2(u, c);
  positive = u > 0;
  annotation(experiment(StopTime = 1, Interval = 0.1));
end Coverage;
