within HexLow.Examples;
model Flight60 "Simulated analogue of the 60 s outdoor flight (Figs 11-12, Table 2), SMC, wind drag"
  extends HexLow.Examples.BaseClasses.PartialClosedLoop(
    ref(
      t1=0, x1=0, y1=0, z1=0, psi1=0,
      t2=4, x2=0, y2=0, z2=3, psi2=0,
      t3=8, x3=0, y3=0, z3=3, psi3=0,
      t4=13, x4=0, y4=0, z4=6, psi4=0,
      t5=15, x5=0, y5=0, z5=6, psi5=0,
      t6=25, x6=8, y6=0, z6=6, psi6=0,
      t7=31, x7=14, y7=0, z7=0, psi7=0,
      t8=38, x8=22, y8=0, z8=0, psi8=0),
    dist(windSpeed=2.45, windGust=0.85, windDirection=0.785398163397448, windGustFrequency=0.6));
  annotation(experiment(StopTime=60, Interval=1e-4),
    Documentation(info="<html><p>Take off to 3 m, hold, climb to 6 m, fly forward at 6 m from 15 s to (8, 0) at 25 s, then
descend while flying on to (14, 0, 0) at 31 s and (22, 0, 0) at 38 s, so that the attitude
adjustments fall at 15, 25, 30 and 38 s as in Fig. 12: the reference passes 2 m near 28.7 s with
the ACM still asking for attitude, so ATCGP and ALCGP fire and Delta_h (k_z*||e||, at most 3 m, the planner's parameters of every scenario) takes the vehicle back up
(the experiment went back to about 6 m); flight to the destination at that height, arrival near 38 s, release of Delta_h and a
vertical landing. Wind 1.6 to 3.3 m/s (mean 2.45 m/s, gust 0.85 m/s)
through the linear drag, and the default disturbances. The FLC variant is
<code>Flight60FLC</code>.</p></html>"));
end Flight60;
