within HexLow.Examples;
model Case2Landing "Paper Case 2 (Figs 7-9): landing with repositioning; ALCGP raises z_d at 2 m; SMC"
  import HexLow.Constants.D2R;
  extends HexLow.Examples.BaseClasses.PartialClosedLoop(
    ref(
      t={0, 5, 14, 22, 27, 100, 101, 102},
      x={0, 0, 6, 6, 6, 6, 6, 6},
      y={0, 0, 5, 5, 5, 5, 5, 5},
      z={5, 5, 1.5, 1.5, 0, 0, 0, 0},
      psi={0, 0, 2.8*D2R, 2.8*D2R, 2.8*D2R, 2.8*D2R, 2.8*D2R, 2.8*D2R}),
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
