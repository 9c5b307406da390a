within HarnessTests;
block Pass "Passes a unitless Real, an Integer and a Boolean through (direct feedthrough)"
  input Real u(start = 0) "A signal without a unit";
  input Integer k(start = 0);
  input Boolean b(start = false);
  output Real y "= u";
  output Integer j "= k";
  output Boolean c "= b";
equation
  y = u;
  j = k;
  c = b;
  annotation(experiment(StopTime = 1, Interval = 0.01));
end Pass;
