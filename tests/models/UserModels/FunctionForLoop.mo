within UserModels;
model FunctionForLoop "A function evaluating a polynomial with a for loop"
  function poly "a[1] + a[2] x + ... (Horner)"
    input Real a[:];
    input Real x;
    output Real y;
  algorithm
    y := 0;
    for i in size(a, 1):-1:1 loop
      y := y * x + a[i];
    end for;
  end poly;
  parameter Real a[3] = {1, -2, 3};
  output Real y = poly(a, time) "1 - 2 t + 3 t^2";
  annotation(experiment(StopTime = 1, Interval = 0.01));
end FunctionForLoop;
