within UserModels;
model FunctionWhileBreak "Newton iteration for sqrt with while, break and return"
  function newtonSqrt
    input Real a;
    output Real r;
  protected
    Real next;
    Integer k;
  algorithm
    if a <= 0 then
      r := 0;
      return;
    end if;
    r := max(a, 1);
    k := 0;
    while k < 100 loop
      next := 0.5 * (r + a / r);
      if abs(next - r) < 1e-14 * r then
        r := next;
        break;
      end if;
      r := next;
      k := k + 1;
    end while;
  end newtonSqrt;
  output Real y = newtonSqrt(1 + time) "sqrt(1 + t)";
  annotation(experiment(StopTime = 1, Interval = 0.01));
end FunctionWhileBreak;
