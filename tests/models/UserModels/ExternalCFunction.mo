within UserModels;
model ExternalCFunction "An external C function whose code comes in an Include annotation"
  function cubic "a x^3 + x, in C"
    input Real a;
    input Real x;
    output Real y;
  external "C" y = userCubic(a, x)
    annotation(Include = "static double userCubic(double a, double x) { return a * x * x * x + x; }");
  end cubic;
  output Real y = cubic(2, time) "2 t^3 + t";
  annotation(experiment(StopTime = 1, Interval = 0.01));
end ExternalCFunction;
