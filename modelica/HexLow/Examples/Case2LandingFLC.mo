within HexLow.Examples;
model Case2LandingFLC "Paper Case 2 with the FLC controller in the controller slot"
  extends HexLow.Examples.Case2Landing(redeclare HexLow.Controllers.FLC ctrl(par=par));
  annotation(experiment(StopTime=32, Interval=1e-4),
    Documentation(info="<html><p>As <code>Case2Landing</code>, identical conditions, with the
FLC controller: the comparison of Figs 8 and 9.</p></html>"));
end Case2LandingFLC;
