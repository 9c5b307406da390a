within HexLow.Examples;
model Hover "Take-off to 5 m and hover with the SMC, no disturbance"
  extends HexLow.Examples.BaseClasses.PartialClosedLoop(dist(enable=false));
  annotation(experiment(StopTime=15, Interval=1e-4),
    Documentation(info="<html><p>Vertical take-off from rest on the ground to 5 m (reference
reaches 5 m at t = 6 s) and hover. Shows that the SMC settles to |z_e| &lt; 1 cm with level
attitude when nothing disturbs it.</p></html>"));
end Hover;
