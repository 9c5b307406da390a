within UserModels;
model FunctionMultipleOutputs "A function with two outputs, called as (a, b) = f(x)"
  function polar "Cartesian to polar"
    input Real x;
    input Real y;
    output Real r;
    output Real phi;
  algorithm
    r := sqrt(x ^ 2 + y ^ 2);
    phi := atan2(y, x);
  end polar;
  Real r;
  Real phi;
equation
  (r, phi) = polar(cos(time), 2 * sin(time));
  annotation(experiment(StopTime = 1, Interval = 0.01));
end FunctionMultipleOutputs;
