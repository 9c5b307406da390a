within HexLow.Examples;
model HoverDisturbed "Take-off to 5 m and hover with the SMC under the default disturbances"
  extends HexLow.Examples.BaseClasses.PartialClosedLoop;
  annotation(experiment(StopTime=20, Interval=1e-4),
    Documentation(info="<html><p>As <code>Hover</code>, with the default sinusoidal disturbances on
all four channels from t = 0: shows the SMC's rejection, roll and pitch within 2 degrees in
steady hover.</p></html>"));
end HoverDisturbed;
