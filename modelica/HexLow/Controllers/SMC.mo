within HexLow.Controllers;
block SMC "Sliding-mode controllers PL-SMC (eq 15-20) and AL-SMC (eq 25-29), sign-corrected, with the boundary layer of eq (19)"
  extends HexLow.Interfaces.PartialController;
  parameter Real k1z(unit="1/s", min=0) = 2 "PL-SMC surface gain k1 on z_e (sigma_z = k1z*z_e + k2z*dz_e)"
    annotation(Dialog(group="PL-SMC (altitude)"));
  parameter Real k2z(unit="1", min=1e-6) = 1 "PL-SMC surface gain k2 on dz_e" annotation(Dialog(group="PL-SMC (altitude)"));
  parameter Real lambdaz(unit="N", min=0) = 82.77
    "PL-SMC switching gain lambda_z (> largest |d_z|; tuned, see Documentation)"
    annotation(Dialog(group="PL-SMC (altitude)"));
  parameter Real deltaz(unit="m/s", min=1e-9) = 0.05 "PL-SMC boundary-layer width delta_z"
    annotation(Dialog(group="PL-SMC (altitude)"));
  parameter Real k1[3](each unit="1/s", each min=0) = fill(136.6, 3)
    "AL-SMC surface gains k1 (roll, pitch, yaw): sigma = k1*eta_e + k2*deta_e" annotation(Dialog(group="AL-SMC (attitude)"));
  parameter Real k2[3](each unit="1", each min=1e-6) = {1, 1, 1} "AL-SMC surface gains k2 (roll, pitch, yaw)"
    annotation(Dialog(group="AL-SMC (attitude)"));
  parameter Real lambda[3](each unit="N.m", each min=0) = fill(7.552, 3)
    "AL-SMC switching gains (roll, pitch, yaw; each > the largest disturbance torque about its axis)"
    annotation(Dialog(group="AL-SMC (attitude)"));
  parameter Real delta[3](each unit="rad/s", each min=1e-9) = fill(0.1836, 3)
    "AL-SMC boundary-layer widths (roll, pitch, yaw)" annotation(Dialog(group="AL-SMC (attitude)"));

  Real dz_e(unit="m/s") "Vertical velocity error vz_d - vz";
  Real deta_e[3](each unit="rad/s") "Euler-rate errors eta_d_dot - eta_dot (roll, pitch, yaw)";
  Real sigma_z(unit="m/s") "Altitude sliding variable (eq 15)";
  Real sigma[3](each unit="rad/s") "Attitude sliding variables (eq 25; roll, pitch, yaw)";
  Real v[3](each unit="rad/s2") "Equivalent Euler-angle acceleration (k1/k2)*deta_e";
  Real U1eq(unit="N") "Equivalent thrust (eq 16, sign-corrected)";
  Real Ueq[3](each unit="N.m") "Equivalent torques I*W*v (eq 26, sign-corrected, A_eta^-1 = I*W)";
equation
  assert(deltaz > 0 and min(delta) > 0, "HexLow.Controllers.SMC: every boundary-layer width delta must be > 0");
  dz_e = vz_d - vz;
  deta_e = {phi_d_dot - phi_dot, theta_d_dot - theta_dot, psi_d_dot - psi_dot};
  sigma_z = k1z*z_e + k2z*dz_e;
  sigma = k1 .* {phi_e, theta_e, psi_e} + k2 .* deta_e;

  // PL-SMC: U1 = m/(cos(phi) cos(theta))*(g + az_d + (k1/k2)*dz_e) + lambda*sat(sigma_z)
  U1eq = par.m/cosTilt*(par.g + az_d + k1z/k2z*dz_e);
  U1c = U1eq + lambdaz*HexLow.Functions.sat(sigma_z, deltaz);

  // AL-SMC: U_eta = I*W*(ddeta_d + (k1/k2)*deta_e) + lambda*sat(sigma_eta), ddeta_d = 0
  v = k1 ./ k2 .* deta_e;
  Ueq[1] = par.Ix*(v[1] - sin(theta)*v[3]);
  Ueq[2] = par.Iy*(cos(phi)*v[2] + sin(phi)*cos(theta)*v[3]);
  Ueq[3] = par.Iz*(-sin(phi)*v[2] + cos(phi)*cos(theta)*v[3]);
  U2 = Ueq[1] + lambda[1]*HexLow.Functions.sat(sigma[1], delta[1]);
  U3 = Ueq[2] + lambda[2]*HexLow.Functions.sat(sigma[2], delta[2]);
  U4 = Ueq[3] + lambda[3]*HexLow.Functions.sat(sigma[3], delta[3]);
  annotation(Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Text(extent={{-90,70},{90,30}}, textString="PL-SMC", textColor={0,0,127}),
      Text(extent={{-90,20},{90,-20}}, textString="AL-SMC", textColor={0,0,127}),
      Line(points={{-60,-70},{-20,-70},{20,-30},{60,-30}}, color={0,0,127})}),
    Documentation(info="<html>
<p>With errors e = desired - actual (eq 7) the printed laws (20) and (29) reduce thrust and torque
when the vehicle lags its target, which is unstable; they equal the forms below when the errors
are taken as actual - desired and the desired accelerations are zero. Implemented:</p>
<ul>
<li>PL-SMC: sigma_z = k1z*z_e + k2z*dz_e (15),
U1 = m/(cos(phi) cos(theta))*(g + az_d + (k1z/k2z)*dz_e) + lambdaz*sat(sigma_z) (16, 18, 20);</li>
<li>AL-SMC: sigma = k1*eta_e + k2*deta_e per axis (25),
U_eta = I*W*((k1/k2)*deta_e) + lambda*sat(sigma) (26, 28, 29), element-wise sat (19).
A_eta of eq (6) is taken as W^-1*I^-1 (the printed matrix times I cannot be right
dimensionally), so A_eta^-1 = I*W with W the map from Euler rates to body rates.</li>
</ul>
<p>The Euler-angle rates are the AVC outputs of the plant; the desired Euler rates are the
planner's filtered derivatives of the ACM demand (inputs, default 0), the desired Euler
accelerations are taken as zero (their term I*W*ddeta_d is small against lambda). The vertical feed-forward
vz_d, az_d is used when connected. Near the surface the law is linear with gains
lambda*k1/delta and lambda*k2/delta; with the defaults that is 5 620 N.m/rad and 41 N.m.s/rad in
roll, a closed-loop pole at lambda*k2/(delta*Ix) = 7 300 1/s on Table 1's inertia: a
co-simulation with the controller held between communication points needs a macro step below
about 1e-4 s.</p>
<h4>Gains</h4>
<p>The paper publishes none. The defaults are the output of the project's one tuning procedure
(<code>make tune</code>: <code>pyharness tune</code>, docs/campaigns.md), the same cost, bounds
(controllers.toml) and budget as the PID's and the FLC's, rounded to 4 digits, on the Table 1
vehicle: Case 2 to 16 s, 3 disturbance samples of seed 0, budget 80, from the hand-set
k1 = 6 1/s, lambda = 10 N.m, delta = 0.1 rad/s, lambda_z = 30 N (cost 7.39) to cost 2.94
(tuned/case2_landing/smc/tuned.json). The three axes share one value of each gain, as the search
sets them. On the physically consistent vehicle (<code>par.consistent = true</code>) the same
procedure gives k1 = 14.19 1/s, lambda = 6.892 N.m, delta = 0.2111 rad/s, lambda_z = 42.16 N (100
samples, with the common U1max = 100 N; tuned/case2_landing_consistent/smc/tuned.json), which
scenarios/case2_landing_consistent.toml sets.</p>
<p>Theorems 1 and 2: with the boundary layer the error converges to a band of about
delta*d_max/(lambda*k1), not to zero.</p>
</html>"));
end SMC;
