within ExporterTests;
model ArrayLiteralInComponent "Array literals inside a component's equations and bindings name the component's variables"
  block Mix
    parameter Real a = 2 "A parameter of the component, also a name of the enclosing model";
    parameter Real M[2, 2] = {{1, 2}, {3, 4}};
    final parameter Real D[2, 2] = diagonal({a, 10*a})*M "Scaled rows, an array literal in a call";
    input Real u;
    Real v[2];
  equation
    v = M*{u, a};
  end Mix;
  parameter Real a = 5 "Not the component's a";
  Real u = 7;
  Mix mix(u = time);
  output Real y1 = mix.v[1];
  output Real y2 = mix.v[2];
  output Real d = mix.D[2, 1];
  annotation(experiment(StopTime = 1, Interval = 0.1));
end ArrayLiteralInComponent;
