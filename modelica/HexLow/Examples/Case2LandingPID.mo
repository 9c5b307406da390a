within HexLow.Examples;
model Case2LandingPID "Paper Case 2 with the PID controller in the controller slot"
  extends HexLow.Examples.Case2Landing(redeclare HexLow.Controllers.PID ctrl(par=par));
  annotation(experiment(StopTime=32, Interval=1e-4),
    Documentation(info="<html><p>As <code>Case2Landing</code>, identical conditions, with the
PID controller: the comparison of Figs 8 and 9.</p></html>"));
end Case2LandingPID;
