within UserModels;
model FunctionIfReturn "A saturation function with if/elseif and early return, integrated"
  function sat
    input Real u;
    input Real lo;
    input Real hi;
    output Real y;
  algorithm
    if u > hi then
      y := hi;
      return;
    elseif u < lo then
      y := lo;
      return;
    end if;
    y := u;
  end sat;
  Real x(start = 0, fixed = true);
equation
  der(x) = sat(2 * time, 0, 1) "= 2t until t = 0.5, then 1";
  annotation(experiment(StopTime = 1, Interval = 0.01));
end FunctionIfReturn;
