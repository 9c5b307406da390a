within HexLow.Examples;
model Case1Takeoff "Paper Case 1 (Figs 4-6): autonomous take-off with near-ground control, SMC, disturbances on"
  import HexLow.Constants.D2R;
  extends HexLow.Examples.BaseClasses.PartialClosedLoop(
    ref(
      t={0, 3.4, 5.2, 7.5, 12.5, 14.5, 100, 101},
      x={1.5, 1.5, 1.5, 3.5, 3.5, 2.5, 2.5, 2.5},
      y={-5.6, -5.6, -5.6, -3.5, -3.5, -2.5, -2.5, -2.5},
      z={0, 5, 5, 5, 5, 5, 5, 5},
      psi={10*D2R, 10*D2R, 10*D2R, 10*D2R, 10*D2R, 0, 0, 0}));
  annotation(experiment(StopTime=20, Interval=1e-4),
    Documentation(info="<html><p>The vehicle rests on the ground at the origin; the horizontal reference is already at
(1.5, -5.6) m with yaw 10 degrees, so the ACM asks for about 32 degrees of roll and 9.5 degrees
of pitch from the start. ATCGP holds the desired attitude at zero while z &le; z_cg = 2 m; the
altitude reference (quintic, 0 to 5 m in 3.4 s) crosses 2 m at 1.52 s, so that the reset lasts
for t &lt; 1.5 s as in Fig. 4. Further reference
changes at 5.2 s and 12.5 s give the attitude transients of Fig. 5. Default disturbances.</p></html>"));
end Case1Takeoff;
