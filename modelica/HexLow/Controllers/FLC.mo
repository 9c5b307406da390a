within HexLow.Controllers;
block FLC "Fuzzy logic controller: a Sugeno fuzzy PD per channel plus a clamped integral"
  extends HexLow.Interfaces.PartialController;
  parameter Real ezN(unit="m", min=1e-9) = 1 "Altitude error at the edge of the fuzzy universe" annotation(Dialog(group="Altitude"));
  parameter Real dezN(unit="m/s", min=1e-9) = 1.3 "Vertical speed error at the edge of the fuzzy universe" annotation(Dialog(group="Altitude"));
  parameter Real azN(unit="m/s2", min=0) = 40.75 "Vertical acceleration for the consequent 1" annotation(Dialog(group="Altitude"));
  parameter Real KIz(unit="1/s3", min=0) = 2 "Altitude integral gain (per unit mass)" annotation(Dialog(group="Altitude"));
  parameter Real eAttN(unit="rad", displayUnit="deg", min=1e-9) = 0.02412 "Roll/pitch error at the edge of the fuzzy universe" annotation(Dialog(group="Roll and pitch"));
  parameter Real deAttN(unit="rad/s", min=1e-9) = 26.11 "Roll/pitch rate error at the edge of the fuzzy universe" annotation(Dialog(group="Roll and pitch"));
  parameter Real UattN(unit="N.m", min=0) = 17.53 "Roll/pitch torque for the consequent 1" annotation(Dialog(group="Roll and pitch"));
  parameter Real KIatt(unit="N.m/(rad.s)", min=0) = 600 "Roll/pitch integral gain" annotation(Dialog(group="Roll and pitch"));
  parameter Real eYawN(unit="rad", displayUnit="deg", min=1e-9) = 0.1 "Yaw error at the edge of the fuzzy universe" annotation(Dialog(group="Yaw"));
  parameter Real deYawN(unit="rad/s", min=1e-9) = 4 "Yaw rate error at the edge of the fuzzy universe" annotation(Dialog(group="Yaw"));
  parameter Real UyawN(unit="N.m", min=0) = 5 "Yaw torque for the consequent 1" annotation(Dialog(group="Yaw"));
  parameter Real KIyaw(unit="N.m/(rad.s)", min=0) = 300 "Yaw integral gain" annotation(Dialog(group="Yaw"));
  parameter Real aImax(unit="m/s2", min=0) = 3 "Largest vertical acceleration of the altitude integral" annotation(Dialog(group="Anti-windup"));
  parameter Real UImax(unit="N.m", min=0) = 8 "Largest torque of an attitude integral" annotation(Dialog(group="Anti-windup"));
  final parameter Real xiZmax(unit="m.s") = aImax/max(KIz, 1e-12) "Clamp of the altitude error integral (derived)";
  final parameter Real xiAttMax(unit="rad.s") = UImax/max(KIatt, 1e-12) "Clamp of the roll and pitch error integrals (derived)";
  final parameter Real xiYawMax(unit="rad.s") = UImax/max(KIyaw, 1e-12) "Clamp of the yaw error integral (derived)";

  HexLow.Controllers.Internal.FuzzyPD fz(e(unit="m"), de(unit="m/s"), u(unit="m/s2"),
    eN(unit="m")=ezN, deN(unit="m/s")=dezN, uN(unit="m/s2")=azN) "Fuzzy PD of the altitude";
  HexLow.Controllers.Internal.FuzzyPD fphi(e(unit="rad", displayUnit="deg"), de(unit="rad/s"), u(unit="N.m"),
    eN(unit="rad", displayUnit="deg")=eAttN, deN(unit="rad/s")=deAttN, uN(unit="N.m")=UattN) "Fuzzy PD of the roll";
  HexLow.Controllers.Internal.FuzzyPD ftheta(e(unit="rad", displayUnit="deg"), de(unit="rad/s"), u(unit="N.m"),
    eN(unit="rad", displayUnit="deg")=eAttN, deN(unit="rad/s")=deAttN, uN(unit="N.m")=UattN) "Fuzzy PD of the pitch";
  HexLow.Controllers.Internal.FuzzyPD fpsi(e(unit="rad", displayUnit="deg"), de(unit="rad/s"), u(unit="N.m"),
    eN(unit="rad", displayUnit="deg")=eYawN, deN(unit="rad/s")=deYawN, uN(unit="N.m")=UyawN) "Fuzzy PD of the yaw";
  Real xiZ(unit="m.s", start=0, fixed=true) "Integral of the altitude error (clamped)";
  Real xiPhi(unit="rad.s", start=0, fixed=true) "Integral of the roll error (clamped)";
  Real xiTheta(unit="rad.s", start=0, fixed=true) "Integral of the pitch error (clamped)";
  Real xiPsi(unit="rad.s", start=0, fixed=true) "Integral of the yaw error (clamped)";
equation
  fz.e = z_e;
  fz.de = vz_d - vz;
  fphi.e = phi_e;
  fphi.de = -phi_dot;
  ftheta.e = theta_e;
  ftheta.de = -theta_dot;
  fpsi.e = psi_e;
  fpsi.de = -psi_dot;
  // conditional integration (anti-windup): an integral runs only while its error is inside the
  // fuzzy universe, where the PD is not saturated, and stops outwards at its clamp; with the clamp
  // alone, a 4.5 m jump of z_d wound xiZ up to its limit and the vehicle overshot by 4 m
  // noEvent on purpose: the clamp switches only der(xi), xi itself stays continuous, and an
  // event at every sign change of the error would stop the integrator at each oscillation about
  // the reference; the error-controlled integrators step over the kink (no event indicator)
  der(xiZ) = noEvent(if abs(z_e) >= ezN or (xiZ >= xiZmax and z_e > 0) or (xiZ <= -xiZmax and z_e < 0) then 0 else z_e);
  der(xiPhi) = noEvent(if abs(phi_e) >= eAttN or (xiPhi >= xiAttMax and phi_e > 0) or (xiPhi <= -xiAttMax and phi_e < 0) then 0 else phi_e);
  der(xiTheta) = noEvent(if abs(theta_e) >= eAttN or (xiTheta >= xiAttMax and theta_e > 0) or (xiTheta <= -xiAttMax and theta_e < 0) then 0 else theta_e);
  der(xiPsi) = noEvent(if abs(psi_e) >= eYawN or (xiPsi >= xiYawMax and psi_e > 0) or (xiPsi <= -xiYawMax and psi_e < 0) then 0 else psi_e);
  U1c = par.m*(par.g + az_d + fz.u + KIz*xiZ)/cosTilt;
  U2 = fphi.u + KIatt*xiPhi;
  U3 = ftheta.u + KIatt*xiTheta;
  U4 = fpsi.u + KIyaw*xiPsi;
  annotation(Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Text(extent={{-90,70},{90,20}}, textString="FLC", textColor={0,0,127}),
      Line(points={{-80,-70},{-50,-20},{-20,-70},{10,-20},{40,-70},{70,-20}}, color={0,0,127})}),
    Documentation(info="<html>
<p>Each channel (altitude, roll, pitch, yaw) has a fuzzy PD,
<code>Internal.FuzzyPD</code> (seven triangular membership functions on the normalised error and
error rate, a 49-rule table, singleton consequents, weighted-average defuzzification; see its
documentation for the rule table), plus an integral that removes the steady error the PD alone
would leave. Anti-windup by conditional integration: the integral runs only while its error is
inside the fuzzy universe (|e| &lt; eN, the PD not saturated) and stops integrating outwards at its
clamp.</p>
<ul>
<li>U1 = m*(g + az_d + a_fuzzy + KIz*&int;z_e)/(cos(phi) cos(theta)), a_fuzzy in [-azN, azN];</li>
<li>U2, U3, U4 = torque_fuzzy + KI*&int;e, torque_fuzzy in [-UN, UN].</li>
</ul>
<p>Small-signal gains near zero error (slope 0.75 of the rule surface): roll/pitch
0.75*UattN/eAttN and 0.75*UattN/deAttN, 545 N.m/rad and 0.50 N.m.s/rad with the defaults.</p>
<h4>Gains</h4>
<p>The paper publishes none. The scaling factors eAttN, UattN, deAttN and azN are the output of
the project's one tuning procedure (<code>make tune</code>: <code>pyharness tune</code>,
docs/campaigns.md), the same cost, bounds (controllers.toml) and budget as the SMC's and the
PID's, rounded to 4 digits, on the Table 1 vehicle: Case 2 to 16 s, 3 disturbance samples of
seed 0, budget 80, from the hand-set eAttN = 0.1 rad, UattN = 8 N.m, deAttN = 6.5 rad/s,
azN = 6 m/s2 (cost 8.47) to cost 3.85 (tuned/case2_landing/flc/tuned.json). On the physically
consistent vehicle (<code>par.consistent = true</code>) the same procedure gives eAttN = 0.06128 rad,
UattN = 31.97 N.m, deAttN = 0.9904 rad/s, azN = 160 m/s2, on its bound (100 samples, with the common U1max = 100 N;
tuned/case2_landing_consistent/flc/tuned.json), which scenarios/case2_landing_consistent.toml
sets. The other factors and the integral gains are hand-set.</p>
</html>"));
end FLC;
