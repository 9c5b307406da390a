within HexLow.Examples;
model MisoperationWithoutPlanners "Ablation: a large roll misoperation while hovering at 0.5 m, CG planners off"
  extends HexLow.Examples.BaseClasses.PartialClosedLoop(
    ref(t={0, 4, 1000, 1001, 1002, 1003, 1004, 1005}, z={0, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5}),
    dist(misStart=8, misDuration=1.5, misRise=0.1, misPhi=1.5),
    planner(useATCGP=false, useALCGP=false));
  annotation(experiment(StopTime=9, Interval=1e-4),
    Documentation(info="<html><p>Not in the paper; the point of the paper. The vehicle hovers at
0.5 m under the default disturbances; at t = 8 s an operator's wrong input of 1.5 rad (86 degrees)
of roll is added to the desired attitude, after the CG planners, for 1.5 s. With ATCGP and ALCGP off, the vehicle follows it: it tilts past the overturn angle and a rotor disc strikes the ground (plant.overturned). The experiment ends 1 s
after the strike: the tumble that follows reaches a pitch of 90 degrees at 9.24 s, where the plant's
Euler-angle kinematics (eq 4) are singular.</p></html>"));
end MisoperationWithoutPlanners;
