within HexLow.Examples;
model MisoperationWithPlanners "Ablation: a large roll misoperation while hovering at 0.5 m, CG planners on"
  extends HexLow.Examples.BaseClasses.PartialClosedLoop(
    ref(t={0, 4, 1000, 1001, 1002, 1003, 1004, 1005}, z={0, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5}),
    dist(misStart=8, misDuration=1.5, misRise=0.1, misPhi=1.5),
    planner(useATCGP=true, useALCGP=true));
  annotation(experiment(StopTime=8.4, Interval=1e-4),
    Documentation(info="<html><p>Not in the paper; the point of the paper. The vehicle hovers at
0.5 m under the default disturbances; at t = 8 s an operator's wrong input of 1.5 rad (86 degrees)
of roll is added to the desired attitude, after the CG planners, for 1.5 s. ATCGP cannot zero it;
ALCGP answers the attitude error by raising z_d (by k_z*||e||, at most 3 m). Measured: the vehicle
still overturns and a rotor disc strikes the ground at 8.2 s, as without the planners (claim A1,
docs/paper-notes.md). The experiment ends 0.2 s after the strike: the tumble then swings through
a roll of 90 degrees and toward the Euler-angle singularity of eq 4 (a variable-step ME
integrator at its defaults gives up at 8.49 s).</p></html>"));
end MisoperationWithPlanners;
