within HexLow.Examples;
model Flight60 "Simulated analogue of the 60 s outdoor flight (Figs 11-12, Table 2), SMC, wind drag"
  import HexLow.Constants.pi;
  extends HexLow.Examples.BaseClasses.PartialClosedLoop(
    ref(
      t={0, 4, 8, 13, 15, 25, 31, 38},
      x={0, 0, 0, 0, 0, 8, 14, 22},
      z={0, 3, 3, 6, 6, 6, 0, 0}),
    dist(windSpeed=2.45, windGust=0.85, windDirection=pi/4, windGustFrequency=0.6));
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
