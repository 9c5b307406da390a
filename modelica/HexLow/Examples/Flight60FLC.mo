within HexLow.Examples;
model Flight60FLC "The 60 s flight with the fuzzy controller"
  extends HexLow.Examples.Flight60(redeclare HexLow.Controllers.FLC ctrl(par=par));
  annotation(experiment(StopTime=60, Interval=1e-4),
    Documentation(info="<html><p>As <code>Flight60</code>, with the FLC: the comparison of
Figs 11, 12 and Table 2.</p></html>"));
end Flight60FLC;
