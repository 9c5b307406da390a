within HexLow.Examples;
model Case1Takeoff "Paper Case 1 (Figs 4-6): autonomous take-off with near-ground control, SMC, disturbances on"
  extends HexLow.Examples.BaseClasses.PartialClosedLoop(
    ref(
      t1=0, x1=1.5, y1=-5.6, z1=0, psi1=0.174532925199433,
      t2=3.4, x2=1.5, y2=-5.6, z2=5, psi2=0.174532925199433,
      t3=5.2, x3=1.5, y3=-5.6, z3=5, psi3=0.174532925199433,
      t4=7.5, x4=3.5, y4=-3.5, z4=5, psi4=0.174532925199433,
      t5=12.5, x5=3.5, y5=-3.5, z5=5, psi5=0.174532925199433,
      t6=14.5, x6=2.5, y6=-2.5, z6=5, psi6=0,
      t7=100, x7=2.5, y7=-2.5, z7=5, psi7=0,
      t8=101, x8=2.5, y8=-2.5, z8=5, psi8=0));
  annotation(experiment(StopTime=20, Interval=1e-4),
    Documentation(info="<html><p>The vehicle rests on the ground at the origin; the horizontal reference is already at
(1.5, -5.6) m with yaw 10 degrees, so the ACM asks for about 32 degrees of roll and 9.5 degrees
of pitch from the start. ATCGP holds the desired attitude at zero while z &le; z_cg = 2 m; the
altitude reference (quintic, 0 to 5 m in 3.4 s) crosses 2 m at 1.52 s, so that the reset lasts
for t &lt; 1.5 s as in Fig. 4. Further reference
changes at 5.2 s and 12.5 s give the attitude transients of Fig. 5. Default disturbances.</p></html>"));
end Case1Takeoff;
