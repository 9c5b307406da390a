within HexLow.Examples;
model Case2Landing "Paper Case 2 (Figs 7-9): landing with repositioning; ALCGP raises z_d at 2 m; SMC"
  extends HexLow.Examples.BaseClasses.PartialClosedLoop(
    ref(
      t1=0, x1=0, y1=0, z1=5, psi1=0,
      t2=5, x2=0, y2=0, z2=5, psi2=0,
      t3=14, x3=6, y3=5, z3=1.5, psi3=0.0488692190558412,
      t4=22, x4=6, y4=5, z4=1.5, psi4=0.0488692190558412,
      t5=27, x5=6, y5=5, z5=0, psi5=0.0488692190558412,
      t6=100, x6=6, y6=5, z6=0, psi6=0.0488692190558412,
      t7=101, x7=6, y7=5, z7=0, psi7=0.0488692190558412,
      t8=102, x8=6, y8=5, z8=0, psi8=0.0488692190558412),
    plant(z0=5));
  annotation(experiment(StopTime=32, Interval=1e-4),
    Documentation(info="<html><p>Hover at 5 m, then from t = 5 s descend while repositioning to (6, 5) m; the
reference passes 2 m at about 11.5 s before the target is reached, so the ACM demand is not zero
there, the yaw's included: the heading turns towards the target, from 0 to 2.8 degrees
(0.0489 rad, the yaw the paper's SMC holds in 11-13 s) between 5 s and 14 s. ATCGP zeroes the
attitude, ALCGP raises z_d by Delta_h = 3 m; level flight to the target at z_ref + 3 m, release
of Delta_h at the target, hover, and a vertical landing (z_ref 1.5 m to 0 from 22 s to 27 s).
Default disturbances. The same scenario with the other controllers is <code>Case2LandingPID</code> and <code>Case2LandingFLC</code>.</p></html>"));
end Case2Landing;
