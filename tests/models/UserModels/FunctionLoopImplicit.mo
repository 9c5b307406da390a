within UserModels;
model FunctionLoopImplicit "A function with a for loop inside an equation that is solved for its argument"
  function poly "c[1] + c[2] y + c[3] y^2 + ..., by Horner's rule"
    input Real c[:];
    input Real y;
    output Real p;
  algorithm
    p := 0;
    for k in size(c, 1):-1:1 loop
      p := p * y + c[k];
    end for;
  end poly;
  Real y(start = 0.5) "the root of y + y^3 = 1 + time";
equation
  poly({0, 1, 0, 1}, y) = 1 + time;
  annotation(experiment(StopTime = 1, Interval = 0.01));
end FunctionLoopImplicit;
