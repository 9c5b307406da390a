within UserModels;
model ExternalCNoInclude "An external C function of the C library, declared without an Include annotation"
  function csin "sin of the C library"
    input Real u;
    output Real y;
  external "C" y = sin(u);
  end csin;
  function chypot "hypot of the C library, the external call left implicit"
    input Real x;
    input Real y;
    output Real h;
  external "C" h = hypot(x, y);
  end chypot;
  output Real y = csin(time) "sin(t)";
  output Real h = chypot(3 * time, 4 * time) "5 t";
  annotation(experiment(StopTime = 1, Interval = 0.01));
end ExternalCNoInclude;
