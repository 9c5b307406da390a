within HexLow.Controllers;
block PID "PID altitude and attitude controller with clamped integrators (anti-windup) and output limits"
  // U1max is PartialController's (a limit for every controller); the PID bounds its own thrust
  // command U1c by it too, as it did before the limit was common
  extends HexLow.Interfaces.PartialController(U1max=120);
  parameter Real pz(unit="rad/s", min=0) = 2.717 "Triple closed-loop pole of the altitude loop (K_P = 3p^2, K_I = p^3, K_D = 3p)"
    annotation(Dialog(group="Gains"));
  parameter Real pAtt(unit="rad/s", min=0) = 99.13 "Triple closed-loop pole of the roll and pitch loops"
    annotation(Dialog(group="Gains"));
  parameter Real pYaw(unit="rad/s", min=0) = 76.22 "Triple closed-loop pole of the yaw loop"
    annotation(Dialog(group="Gains"));
  final parameter Real KPz(unit="1/s2") = 3*pz^2 "Altitude proportional gain (per unit mass)" annotation(Dialog(group="Gains"));
  final parameter Real KIz(unit="1/s3") = pz^3 "Altitude integral gain (per unit mass)" annotation(Dialog(group="Gains"));
  final parameter Real KDz(unit="1/s") = 3*pz "Altitude derivative gain (per unit mass)" annotation(Dialog(group="Gains"));
  final parameter Real KPatt(unit="1/s2") = 3*pAtt^2 "Roll/pitch proportional gain (per unit inertia)" annotation(Dialog(group="Gains"));
  final parameter Real KIatt(unit="1/s3") = pAtt^3 "Roll/pitch integral gain (per unit inertia)" annotation(Dialog(group="Gains"));
  final parameter Real KDatt(unit="1/s") = 3*pAtt "Roll/pitch derivative gain (per unit inertia)" annotation(Dialog(group="Gains"));
  final parameter Real KPyaw(unit="1/s2") = 3*pYaw^2 "Yaw proportional gain (per unit inertia)" annotation(Dialog(group="Gains"));
  final parameter Real KIyaw(unit="1/s3") = pYaw^3 "Yaw integral gain (per unit inertia)" annotation(Dialog(group="Gains"));
  final parameter Real KDyaw(unit="1/s") = 3*pYaw "Yaw derivative gain (per unit inertia)" annotation(Dialog(group="Gains"));
  parameter Real aImax(unit="m/s2", min=0) = 3 "Largest vertical acceleration the altitude integrator may contribute"
    annotation(Dialog(group="Anti-windup"));
  parameter Real UImax(unit="N.m", min=0) = 8 "Largest torque an attitude integrator may contribute"
    annotation(Dialog(group="Anti-windup"));
  parameter Real Umax(unit="N.m", min=0) = 15 "Largest roll and pitch torque command" annotation(Dialog(group="Output limits"));
  parameter Real U4max(unit="N.m", min=0) = 8 "Largest yaw torque command" annotation(Dialog(group="Output limits"));
  final parameter Real xiZmax(unit="m.s") = aImax/max(KIz, 1e-12) "Clamp of the altitude error integral (derived)";
  final parameter Real xiPhiMax(unit="rad.s") = UImax/max(par.Ix*KIatt, 1e-12) "Clamp of the roll error integral (derived)";
  final parameter Real xiThetaMax(unit="rad.s") = UImax/max(par.Iy*KIatt, 1e-12) "Clamp of the pitch error integral (derived)";
  final parameter Real xiPsiMax(unit="rad.s") = UImax/max(par.Iz*KIyaw, 1e-12) "Clamp of the yaw error integral (derived)";

  Real xiZ(unit="m.s", start=0, fixed=true) "Integral of the altitude error (clamped)";
  Real xiPhi(unit="rad.s", start=0, fixed=true) "Integral of the roll error (clamped)";
  Real xiTheta(unit="rad.s", start=0, fixed=true) "Integral of the pitch error (clamped)";
  Real xiPsi(unit="rad.s", start=0, fixed=true) "Integral of the yaw error (clamped)";
  Real azCmd(unit="m/s2") "Vertical acceleration asked of the thrust";
  Real U2c(unit="N.m") "Roll torque before the output limit";
  Real U3c(unit="N.m") "Pitch torque before the output limit";
  Real U4c(unit="N.m") "Yaw torque before the output limit";
equation
  assert(U1max > 0 and Umax > 0 and U4max > 0, "HexLow.Controllers.PID: output limits must be positive");
  assert(aImax >= 0 and UImax >= 0, "HexLow.Controllers.PID: integrator limits must not be negative");
  // clamped integrators: stop integrating outwards at the limit
  // noEvent on purpose: the clamp switches only der(xi), xi itself stays continuous, and an
  // event at every sign change of the error would stop the integrator at each oscillation about
  // the reference; the error-controlled integrators step over the kink (no event indicator)
  der(xiZ) = noEvent(if (xiZ >= xiZmax and z_e > 0) or (xiZ <= -xiZmax and z_e < 0) then 0 else z_e);
  der(xiPhi) = noEvent(if (xiPhi >= xiPhiMax and phi_e > 0) or (xiPhi <= -xiPhiMax and phi_e < 0) then 0 else phi_e);
  der(xiTheta) = noEvent(if (xiTheta >= xiThetaMax and theta_e > 0) or (xiTheta <= -xiThetaMax and theta_e < 0) then 0 else theta_e);
  der(xiPsi) = noEvent(if (xiPsi >= xiPsiMax and psi_e > 0) or (xiPsi <= -xiPsiMax and psi_e < 0) then 0 else psi_e);
  // derivative on the measurement (the desired rates are taken as zero): no derivative kick
  azCmd = az_d + KPz*z_e + KIz*xiZ + KDz*(vz_d - vz);
  U1c = min(par.m*(par.g + azCmd)/cosTilt, U1max);
  U2c = par.Ix*(KPatt*phi_e + KIatt*xiPhi - KDatt*phi_dot);
  U3c = par.Iy*(KPatt*theta_e + KIatt*xiTheta - KDatt*theta_dot);
  U4c = par.Iz*(KPyaw*psi_e + KIyaw*xiPsi - KDyaw*psi_dot);
  U2 = min(max(U2c, -Umax), Umax);
  U3 = min(max(U3c, -Umax), Umax);
  U4 = min(max(U4c, -U4max), U4max);
  annotation(Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Text(extent={{-90,40},{90,-40}}, textString="PID", textColor={0,0,127})}),
    Documentation(info="<html>
<p>Per axis U = I*(K_P e + K_I &int;e + K_D de) (roll, pitch, yaw, with the inertia of the axis)
and U1 = m*(g + az_d + K_P z_e + K_I &int;z_e + K_D dz_e)/(cos(phi) cos(theta)). The gains
place a triple closed-loop pole at p: K_P = 3p^2, K_D = 3p, K_I = p^3. With the defaults the
roll/pitch proportional gain is Ix*3p^2 = 165 N.m/rad on Table 1's inertia.</p>
<h4>Gains</h4>
<p>The paper publishes none. The defaults are the output of the project's one tuning procedure
(<code>make tune</code>: <code>pyharness tune</code>, docs/campaigns.md), the same cost, bounds
(controllers.toml) and budget as the SMC's and the FLC's, rounded to 4 digits, on the Table 1
vehicle: Case 2 to 16 s, 3 disturbance samples of seed 0, budget 80, from the hand-set poles
pz = 4, pAtt = 35, pYaw = 20 rad/s (cost 14.04) to cost 2.30 (tuned/case2_landing/pid/tuned.json).
On the physically consistent vehicle (<code>par.consistent = true</code>) the same procedure gives
pAtt = 10.9, pYaw = 8.904, pz = 1.331 rad/s (100 samples, with the common U1max = 100 N;
tuned/case2_landing_consistent/pid/tuned.json), which scenarios/case2_landing_consistent.toml
sets.</p>
<p><b>Anti-windup</b>: each integrator is clamped; at its limit it stops integrating errors that
would drive it further out (conditional integration). The limits are given as the largest
contribution of the integral term (aImax, UImax). <b>Output limits</b>: U1 &le; U1max (and
&ge; 0 by the interface), |U2|, |U3| &le; Umax, |U4| &le; U4max.</p>
</html>"));
end PID;
