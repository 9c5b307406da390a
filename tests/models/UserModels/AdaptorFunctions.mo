within UserModels;
model AdaptorFunctions "Index reduction through functions with derivative annotations, as the signal adaptors of Modelica.Blocks.Interfaces.Adaptors"
  function state1
    input Real u[2] "value and derivative";
    input Real dummy;
    output Real s;
  algorithm
    s := u[1];
    annotation(derivative(noDerivative = u) = state1der1, InlineAfterIndexReduction = true);
  end state1;
  function state1der1
    input Real u[2];
    input Real dummy;
    input Real dummy_der;
    output Real sder1;
  algorithm
    sder1 := u[2];
    annotation(InlineAfterIndexReduction = true);
  end state1der1;
  function state2
    input Real u[3] "value and two derivatives";
    input Real dummy;
    output Real s;
  algorithm
    s := u[1];
    annotation(derivative(noDerivative = u) = state2der1, InlineAfterIndexReduction = true);
  end state2;
  function state2der1
    input Real u[3];
    input Real dummy;
    input Real dummy_der;
    output Real sder1;
  algorithm
    sder1 := u[2];
    annotation(derivative(noDerivative = u, order = 2) = state2der2, InlineAfterIndexReduction = true);
  end state2der1;
  function state2der2
    input Real u[3];
    input Real dummy;
    input Real dummy_der;
    input Real dummy_der2;
    output Real sder2;
  algorithm
    sder2 := u[3];
    annotation(InlineAfterIndexReduction = true);
  end state2der2;
  parameter Real c = 2;
  parameter Real m = 3;
  parameter Boolean use_der = false annotation(Evaluate = true);
  Real y(start = 1, fixed = true) "the driving state";
  Real dy = -0.5 * y;
  Real ddy = 0.25 * y;
  Real z "a capacitor driven by z = y";
  Real q "its current";
  Real s "a mass driven by s = y";
  Real v;
  Real F "its force";
  Real w "der(q), where use_der (not used: must not count)";
equation
  der(y) = -0.5 * y;
  z = state1({y, dy}, time);
  c * der(z) = q;
  s = state2({y, dy, ddy}, time);
  v = der(s);
  m * der(v) = F;
  w = if use_der then der(q) else 0;
  annotation(experiment(StopTime = 1, Interval = 0.01));
end AdaptorFunctions;
