within HexLow.Planner;
block CGPlanner "Position loop + ACM (eq 22-23) + ATCGP (eq 11) + ALCGP (eq 12-13): reference and measurements -> z_d, eta_d"
  parameter HexLow.Parameters.Table1 par "Vehicle parameters (Table 1; uses m, g, z_cg)" annotation(Dialog(group="Vehicle"));
  parameter Boolean useATCGP = true "= true, if ATCGP zeroes the desired attitude while z <= z_cg"
    annotation(Evaluate=true, Dialog(group="Planners"));
  parameter Boolean useALCGP = true "= true, if ALCGP raises the desired altitude near the ground"
    annotation(Evaluate=true, Dialog(group="Planners"));
  parameter Boolean atcgpZeroesYaw = true
    "= true, if ATCGP also zeroes the desired yaw (eq 11'), = false to zero roll and pitch only"
    annotation(Evaluate=true, Dialog(group="Planners"));
  parameter Real Kp(unit="1/s2", min=0) = 1.0 "Proportional gain of the horizontal position loop"
    annotation(Dialog(group="Position loop"));
  parameter Real Kd(unit="1/s", min=0) = 1.8 "Derivative (velocity) gain of the horizontal position loop"
    annotation(Dialog(group="Position loop"));
  parameter Real tiltMax(unit="rad", displayUnit="deg", min=0, max=1.5) = 0.6
    "Largest tilt the position loop may ask for (horizontal acceleration <= g*tan(tiltMax))"
    annotation(Dialog(group="Position loop"));
  parameter Real U1minFraction(unit="1", min=0.05, max=2) = 1
    "The ACM divides by max(U1, U1minFraction*m*g) (1: never by less than the hover thrust)" annotation(Dialog(group="ACM"));
  parameter Real k_z(unit="m/rad", min=0) = 50
    "Altitude compensation coefficient k_z of eq (12): Delta_h = k_z*||e||, saturated at dhMax"
    annotation(Dialog(group="ALCGP"));
  parameter Real dhMax(unit="m", min=0) = 3 "Largest altitude compensation Delta_h" annotation(Dialog(group="ALCGP"));
  parameter Real eLim(unit="rad", displayUnit="deg", min=0) = 0.05
    "ALCGP fires when ||(phi_acm - phi, theta_acm - theta)|| exceeds this limit" annotation(Dialog(group="ALCGP"));
  parameter Real vDescend(unit="m/s", min=0) = 0.2
    "ALCGP fires only while sinking faster than this (never during climb-out, nor on a hover's oscillation)"
    annotation(Dialog(group="ALCGP"));
  parameter Real rReach(unit="m", min=0) = 0.3
    "ALCGP releases Delta_h when the horizontal distance to the reference is below this" annotation(Dialog(group="ALCGP"));
  parameter Real dhLatch(unit="m", min=0) = 1e-3
    "Once Delta_h exceeds this, ALCGP keeps firing until Delta_h reaches its target" annotation(Dialog(group="ALCGP"));
  parameter Real vReach(unit="m/s", min=0) = 0.2
    "The target counts as reached when the horizontal speeds of the reference and of the vehicle are below this"
    annotation(Dialog(group="ALCGP"));
  parameter Real zRearm(unit="m", min=0) = 0.5
    "ALCGP is re-armed after a release once Delta_h has decayed and z > z_cg + zRearm" annotation(Dialog(group="ALCGP"));
  parameter Real tauRise(unit="s", min=1e-3) = 0.05 "Time constant with which Delta_h is set while firing"
    annotation(Dialog(group="ALCGP"));
  parameter Real tauRelease(unit="s", min=1e-3) = 2 "Time constant with which Delta_h decays after release"
    annotation(Dialog(group="ALCGP"));
  parameter Real tauRate(unit="s", min=1e-4) = 0.02
    "Time constant of the filtered derivative that gives the desired attitude rates"
    annotation(Dialog(group="Attitude rates"));

  HexLow.Interfaces.RealInput x_ref(unit="m", start=0) "Reference x position"
    annotation(Placement(transformation(origin={-107.2,81}, extent={{-7.2,-7.2},{7.2,7.2}})));
  HexLow.Interfaces.RealInput y_ref(unit="m", start=0) "Reference y position"
    annotation(Placement(transformation(origin={-107.2,63}, extent={{-7.2,-7.2},{7.2,7.2}})));
  HexLow.Interfaces.RealInput z_ref(unit="m", start=0) "Reference altitude"
    annotation(Placement(transformation(origin={-107.2,45}, extent={{-7.2,-7.2},{7.2,7.2}})));
  HexLow.Interfaces.RealInput psi_ref(unit="rad", displayUnit="deg", start=0) "Reference yaw"
    annotation(Placement(transformation(origin={-107.2,27}, extent={{-7.2,-7.2},{7.2,7.2}})));
  HexLow.Interfaces.RealInput vx_ref(unit="m/s", start=0) "Reference velocity along x (0 if unknown)"
    annotation(Placement(transformation(origin={-107.2,9}, extent={{-7.2,-7.2},{7.2,7.2}})));
  HexLow.Interfaces.RealInput vy_ref(unit="m/s", start=0) "Reference velocity along y (0 if unknown)"
    annotation(Placement(transformation(origin={-107.2,-9}, extent={{-7.2,-7.2},{7.2,7.2}})));
  HexLow.Interfaces.RealInput vz_ref(unit="m/s", start=0) "Reference vertical velocity (0 if unknown)"
    annotation(Placement(transformation(origin={-107.2,-27}, extent={{-7.2,-7.2},{7.2,7.2}})));
  HexLow.Interfaces.RealInput ax_ref(unit="m/s2", start=0) "Reference acceleration along x (0 if unknown)"
    annotation(Placement(transformation(origin={-107.2,-45}, extent={{-7.2,-7.2},{7.2,7.2}})));
  HexLow.Interfaces.RealInput ay_ref(unit="m/s2", start=0) "Reference acceleration along y (0 if unknown)"
    annotation(Placement(transformation(origin={-107.2,-63}, extent={{-7.2,-7.2},{7.2,7.2}})));
  HexLow.Interfaces.RealInput az_ref(unit="m/s2", start=0) "Reference vertical acceleration (0 if unknown)"
    annotation(Placement(transformation(origin={-107.2,-81}, extent={{-7.2,-7.2},{7.2,7.2}})));
  HexLow.Interfaces.RealInput x(unit="m", start=0) "Measured x position"
    annotation(Placement(transformation(origin={-81,-107.2}, extent={{-7.2,-7.2},{7.2,7.2}}, rotation=90)));
  HexLow.Interfaces.RealInput y(unit="m", start=0) "Measured y position"
    annotation(Placement(transformation(origin={-63,-107.2}, extent={{-7.2,-7.2},{7.2,7.2}}, rotation=90)));
  HexLow.Interfaces.RealInput z(unit="m", start=0) "Measured altitude"
    annotation(Placement(transformation(origin={-45,-107.2}, extent={{-7.2,-7.2},{7.2,7.2}}, rotation=90)));
  HexLow.Interfaces.RealInput vx(unit="m/s", start=0) "Measured velocity along x"
    annotation(Placement(transformation(origin={-27,-107.2}, extent={{-7.2,-7.2},{7.2,7.2}}, rotation=90)));
  HexLow.Interfaces.RealInput vy(unit="m/s", start=0) "Measured velocity along y"
    annotation(Placement(transformation(origin={-9,-107.2}, extent={{-7.2,-7.2},{7.2,7.2}}, rotation=90)));
  HexLow.Interfaces.RealInput vz(unit="m/s", start=0) "Measured vertical velocity"
    annotation(Placement(transformation(origin={9,-107.2}, extent={{-7.2,-7.2},{7.2,7.2}}, rotation=90)));
  HexLow.Interfaces.RealInput phi(unit="rad", displayUnit="deg", start=0) "Measured roll angle"
    annotation(Placement(transformation(origin={27,-107.2}, extent={{-7.2,-7.2},{7.2,7.2}}, rotation=90)));
  HexLow.Interfaces.RealInput theta(unit="rad", displayUnit="deg", start=0) "Measured pitch angle"
    annotation(Placement(transformation(origin={45,-107.2}, extent={{-7.2,-7.2},{7.2,7.2}}, rotation=90)));
  HexLow.Interfaces.RealInput psi(unit="rad", displayUnit="deg", start=0) "Measured yaw angle"
    annotation(Placement(transformation(origin={63,-107.2}, extent={{-7.2,-7.2},{7.2,7.2}}, rotation=90)));
  HexLow.Interfaces.RealInput U1(unit="N", start=51.012) "Thrust from the controller (used by the ACM, eq 22)"
    annotation(Placement(transformation(origin={81,-107.2}, extent={{-7.2,-7.2},{7.2,7.2}}, rotation=90)));
  HexLow.Interfaces.RealInput phi_mis(unit="rad", displayUnit="deg", start=0) "Misoperation added to the roll command after the CG planners"
    annotation(Placement(transformation(origin={-80,108}, extent={{-8,-8},{8,8}}, rotation=270)));
  HexLow.Interfaces.RealInput theta_mis(unit="rad", displayUnit="deg", start=0) "Misoperation added to the pitch command after the CG planners"
    annotation(Placement(transformation(origin={-60,108}, extent={{-8,-8},{8,8}}, rotation=270)));

  HexLow.Interfaces.RealOutput z_d(unit="m") "Desired altitude z_ref + Delta_h (eq 13)"
    annotation(Placement(transformation(origin={108,80}, extent={{-8,-8},{8,8}})));
  HexLow.Interfaces.RealOutput phi_d(unit="rad", displayUnit="deg") "Desired roll after ATCGP, plus the misoperation"
    annotation(Placement(transformation(origin={108,60}, extent={{-8,-8},{8,8}})));
  HexLow.Interfaces.RealOutput theta_d(unit="rad", displayUnit="deg") "Desired pitch after ATCGP, plus the misoperation"
    annotation(Placement(transformation(origin={108,40}, extent={{-8,-8},{8,8}})));
  HexLow.Interfaces.RealOutput psi_d(unit="rad", displayUnit="deg") "Desired yaw after ATCGP"
    annotation(Placement(transformation(origin={108,20}, extent={{-8,-8},{8,8}})));
  HexLow.Interfaces.RealOutput c_z(unit="1") "Near-ground indicator of eq (11): 1 if z <= z_cg, else 0"
    annotation(Placement(transformation(origin={-40,108}, extent={{-8,-8},{8,8}}, rotation=90)));
  HexLow.Interfaces.RealOutput vz_d(unit="m/s") "Desired vertical velocity (reference feed-forward)"
    annotation(Placement(transformation(origin={108,-60}, extent={{-8,-8},{8,8}})));
  HexLow.Interfaces.RealOutput az_d(unit="m/s2") "Desired vertical acceleration (reference feed-forward)"
    annotation(Placement(transformation(origin={108,-80}, extent={{-8,-8},{8,8}})));
  HexLow.Interfaces.RealOutput phi_acm(unit="rad", displayUnit="deg") "Roll demand of the ACM, before ATCGP"
    annotation(Placement(transformation(origin={-20,108}, extent={{-8,-8},{8,8}}, rotation=90)));
  HexLow.Interfaces.RealOutput theta_acm(unit="rad", displayUnit="deg") "Pitch demand of the ACM, before ATCGP"
    annotation(Placement(transformation(origin={0,108}, extent={{-8,-8},{8,8}}, rotation=90)));
  HexLow.Interfaces.RealOutput psi_acm(unit="rad", displayUnit="deg") "Yaw demand before ATCGP (eq 23: the reference yaw)"
    annotation(Placement(transformation(origin={20,108}, extent={{-8,-8},{8,8}}, rotation=90)));
  HexLow.Interfaces.RealOutput phi_d_dot(unit="rad/s") "Desired roll rate: filtered derivative of the ACM demand, zero while ATCGP holds"
    annotation(Placement(transformation(origin={108,0}, extent={{-8,-8},{8,8}})));
  HexLow.Interfaces.RealOutput theta_d_dot(unit="rad/s") "Desired pitch rate: filtered derivative of the ACM demand, zero while ATCGP holds"
    annotation(Placement(transformation(origin={108,-20}, extent={{-8,-8},{8,8}})));
  HexLow.Interfaces.RealOutput psi_d_dot(unit="rad/s") "Desired yaw rate: filtered derivative of the yaw demand, zero while ATCGP holds"
    annotation(Placement(transformation(origin={108,-40}, extent={{-8,-8},{8,8}})));
  HexLow.Interfaces.RealOutput dh(unit="m", start=0, fixed=true) "Altitude compensation Delta_h of ALCGP (latched state)"
    annotation(Placement(transformation(origin={40,108}, extent={{-8,-8},{8,8}}, rotation=90)));
  HexLow.Interfaces.BooleanOutput alcgpFiring "= true, if ALCGP is setting Delta_h"
    annotation(Placement(transformation(origin={60,108}, extent={{-8,-8},{8,8}}, rotation=90)));
  HexLow.Interfaces.BooleanOutput alcgpReleased(start=false, fixed=true)
    "= true, if the target has been reached, so that Delta_h decays and ALCGP cannot fire (latched)"
    annotation(Placement(transformation(origin={80,108}, extent={{-8,-8},{8,8}}, rotation=90)));
  Boolean targetReached
    "= true, if the vehicle is at the target (rHor < rReach, slow) while Delta_h is set: releases ALCGP";
  Boolean rearm "= true, if Delta_h has decayed and the vehicle is above z_cg + zRearm: re-arms ALCGP";
  Boolean alcgpArmed(start=false, fixed=true)
    "= true, from a trigger until Delta_h exceeds dhLatch: keeps ALCGP firing through its first instants";

  Real phiAcmLag(unit="rad", displayUnit="deg", start=0, fixed=true) "First-order lag of phi_acm (for its filtered derivative)";
  Real thetaAcmLag(unit="rad", displayUnit="deg", start=0, fixed=true) "First-order lag of theta_acm (for its filtered derivative)";
  Real psiAcmLag(unit="rad", displayUnit="deg", start=0, fixed=true) "First-order lag of psi_acm (for its filtered derivative)";
  Real ax_c(unit="m/s2") "Commanded acceleration along x before the tilt limit";
  Real ay_c(unit="m/s2") "Commanded acceleration along y before the tilt limit";
  Real aScale(unit="1") "Scale factor of the tilt limit, in (0, 1]";
  Real ax(unit="m/s2") "Commanded acceleration along x";
  Real ay(unit="m/s2") "Commanded acceleration along y";
  Real U1a(unit="N") "Thrust used by the ACM, max(U1, U1minFraction*m*g)";

  Real eNorm(unit="rad", displayUnit="deg") "||e_eta-phi-theta||: norm of the roll and pitch deviation from the ACM demand";
  Real dhTarget(unit="m") "min(k_z*||e||, dhMax): eq (12) saturated at dhMax";
  Boolean alcgpTrigger "= true, if the vehicle is below z_cg, descending, and the ACM demand is not met";
  Real rHor(unit="m") "Horizontal distance to the reference position";
  Real vRef(unit="m/s") "Horizontal speed of the reference";
  Real vHor(unit="m/s") "Horizontal speed of the vehicle";
equation
  // outer position loop: a = a_ref + Kp*(p_ref - p) + Kd*(v_ref - v), tilt limited
  ax_c = ax_ref + Kp*(x_ref - x) + Kd*(vx_ref - vx);
  ay_c = ay_ref + Kp*(y_ref - y) + Kd*(vy_ref - vy);
  aScale = min(1, par.g*tan(tiltMax)/max(sqrt(ax_c^2 + ay_c^2), 1e-9));
  ax = aScale*ax_c;
  ay = aScale*ay_c;

  // ACM (eq 22, 23), asin arguments clamped to [-1, 1]
  U1a = max(U1, U1minFraction*par.m*par.g);
  phi_acm = asin(HexLow.Functions.clamp(par.m*(ax*sin(psi) - ay*cos(psi))/U1a, -1, 1));
  theta_acm = asin(HexLow.Functions.clamp(par.m*(ax*cos(psi) + ay*sin(psi))/(U1a*cos(phi_acm)), -1, 1));
  psi_acm = psi_ref;

  // ATCGP (eq 11) with c_z = 1 iff z <= z_cg (sign(0) would give 1/2)
  c_z = if z <= par.z_cg then 1 else 0;
  // the misoperation (an operator's stick input, or a fault of the command path) enters after the
  // planners: ATCGP cannot zero it, only ALCGP can answer the attitude error it causes
  phi_d = (if useATCGP then phi_acm*(1 - c_z) else phi_acm) + phi_mis;
  theta_d = (if useATCGP then theta_acm*(1 - c_z) else theta_acm) + theta_mis;
  psi_d = if useATCGP and atcgpZeroesYaw then psi_acm*(1 - c_z) else psi_acm;

  // desired attitude rates for the control laws (eta_dot_d of eq 25-29): the derivative of the
  // ACM demand through a first-order filter, (u - lag)/tauRate; not of the ATCGP output, whose
  // jumps at z_cg would give impulses, so zero while ATCGP holds the attitude
  der(phiAcmLag) = (phi_acm - phiAcmLag)/tauRate;
  der(thetaAcmLag) = (theta_acm - thetaAcmLag)/tauRate;
  der(psiAcmLag) = (psi_acm - psiAcmLag)/tauRate;
  phi_d_dot = (if useATCGP then 1 - c_z else 1)*(phi_acm - phiAcmLag)/tauRate;
  theta_d_dot = (if useATCGP then 1 - c_z else 1)*(theta_acm - thetaAcmLag)/tauRate;
  psi_d_dot = (if useATCGP and atcgpZeroesYaw then 1 - c_z else 1)*(psi_acm - psiAcmLag)/tauRate;

  // ALCGP (eq 12, 13): fire on the way down, Delta_h the largest k_z*||e|| of the firing, hold,
  // release at the target
  eNorm = sqrt((phi_acm - phi)^2 + (theta_acm - theta)^2);
  dhTarget = min(k_z*eNorm, dhMax);
  rHor = sqrt((x_ref - x)^2 + (y_ref - y)^2);
  vRef = sqrt(vx_ref^2 + vy_ref^2);
  vHor = sqrt(vx^2 + vy^2);
  alcgpTrigger = z <= par.z_cg and vz < -vDescend and eNorm > eLim;
  // the release latch: set at the target, reset (re-armed) once Delta_h has decayed above z_cg,
  // one firing per approach to the ground: re-armed within it (on the decay of Delta_h alone),
  // ALCGP fired again at the touchdown, where the resting vehicle cannot follow the ACM's demand,
  // and took the PID back up to 3 m (docs/paper-notes.md)
  targetReached = rHor < rReach and vRef < vReach and vHor < vReach and dh > dhLatch;
  rearm = z > par.z_cg + zRearm and dh <= dhLatch;
  when targetReached then
    alcgpReleased = true;
  elsewhen rearm then
    alcgpReleased = false;
  end when;
  // the trigger's ||e|| > eLim reacts at once to Delta_h (through the thrust and the ACM): without
  // this latch the vehicle slides on ||e|| = eLim, the trigger switching at every instant, until
  // Delta_h has crept past dhLatch
  when alcgpTrigger then
    alcgpArmed = true;
  elsewhen dh > dhLatch or alcgpReleased then
    alcgpArmed = false;
  end when;
  // dh < dhTarget - dhLatch, not dh < dhTarget: on the level ground both sides are 0 and the
  // indicator k_z*||e|| - dh, a square root, would sit on zero (an event at every step at t = 0)
  alcgpFiring = useALCGP and dh < dhTarget - dhLatch and not alcgpReleased
    and (alcgpTrigger or alcgpArmed or dh > dhLatch);
  der(dh) = if alcgpFiring then (dhTarget - dh)/tauRise elseif alcgpReleased then -dh/tauRelease else 0;
  z_d = z_ref + dh;
  vz_d = vz_ref;
  az_d = az_ref;
  annotation(Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Rectangle(extent={{-100,100},{100,-100}}, lineColor={0,0,127}, fillColor={255,255,255},
        fillPattern=FillPattern.Solid),
      Text(extent={{-150,-122},{150,-150}}, textString="%name", textColor={0,0,255}),
      Text(extent={{-90,80},{90,40}}, textString="ACM", textColor={0,0,127}),
      Text(extent={{-90,20},{90,-20}}, textString="ATCGP", textColor={0,0,127}),
      Text(extent={{-90,-40},{90,-80}}, textString="ALCGP", textColor={0,0,127}),
      Line(points={{-90,-92},{90,-92}}, color={135,135,135})}),
    Documentation(info="<html>
<h4>Position loop (not in the paper)</h4>
<p>The ACM needs the accelerations the vehicle should have; they come from a PD loop on the
horizontal position with the reference's feed-forward,
a = a_ref + Kp*(p_ref - p) + Kd*(v_ref - v), scaled down to |a| &le; g*tan(tiltMax).</p>
<h4>ACM (eq 22, 23)</h4>
<p>phi = asin(m*(a_x sin(psi) - a_y cos(psi))/U1), theta = asin(m*(a_x cos(psi) + a_y sin(psi))/(U1 cos(phi)))
with the measured yaw and the thrust U1 of the controller, bounded below by
U1minFraction*m*g (default: the hover thrust) so that the resting vehicle, U1 = 0, does not ask
for 90 degrees; both
arguments are clamped to [-1, 1]. The yaw demand is the reference yaw (eq 23).
The misoperation inputs <code>phi_mis</code>, <code>theta_mis</code> (an operator's stick input,
or a fault in the command path) are added to the desired attitude after ATCGP: the planners cannot
zero them (added before ATCGP, the ablation only showed that a product with 0 is 0); they answer
only the attitude error the misoperation causes, through ALCGP.</p>
<h4>ATCGP (eq 11)</h4>
<p>c_z = 1 if z &le; z_cg, else 0 (eq 11 would give 1/2 at z = z_cg); then eta_d' = eta_d*(1 - c_z).
As in eq (11') and Case 1 (yaw 10 degrees reset to 0), all three angles are zeroed; set
<code>atcgpZeroesYaw = false</code> to zero roll and pitch only, as the text says.
With <code>useATCGP = false</code> the ACM demand passes unchanged; c_z is output either way.</p>
<h4>ALCGP (eq 12, 13)</h4>
<p>A static offset z_d + c_z*Delta_h would drop back as soon as z &gt; z_cg and chatter about
z_cg; as printed, repeated application would integrate. Here Delta_h is a continuous state
that acts as a latch:</p>
<ul>
<li><b>fire</b> when the vehicle is below z_cg, descending (vz &lt; -vDescend, so never during
climb-out) and the roll/pitch demand of the ACM is not met, ||e|| &gt; eLim (the trigger), and
keep firing once Delta_h &gt; dhLatch (whatever z does meanwhile) while Delta_h is below its target
k_z*||e|| of eq (12), saturated at dhMax:
d(Delta_h)/dt = (min(k_z*||e||, dhMax) - Delta_h)/tauRise. Delta_h is thus the largest
k_z*||e|| of the firing (proportional to the attitude error, as eq 12), and the parameters are
the same in every scenario (k_z = 50 m/rad: from 2.5 m at the threshold eLim to dhMax = 3 m
at 0.06 rad, the SMC's error in Case 2);
vDescend = 0.2 m/s keeps the oscillation of a disturbed hover from firing it;</li>
<li><b>hold</b> otherwise: d(Delta_h)/dt = 0, so Delta_h keeps its value after z has risen above z_cg;</li>
<li><b>release</b> once the target is reached: the reference has arrived (horizontal speed
below vReach), the vehicle is within rReach of it and has stopped (horizontal speed below
vReach; below z_cg ATCGP would not let it brake). The discrete latch
<code>alcgpReleased</code> (a when clause) remembers this (set when the target is reached
while Delta_h &gt; dhLatch; reset only once Delta_h has decayed and the vehicle is above
z_cg + zRearm: one firing per approach to the ground; re-armed within it, ALCGP fired again at
the touchdown, where the resting vehicle cannot follow the ACM's demand):
d(Delta_h)/dt = -Delta_h/tauRelease.</li>
</ul>
<p>z_d = z_ref + Delta_h. The jump of Delta_h (the paper's (13) is a jump) is not fed forward
to vz_d (it would ask for tens of m/s); vz_d and az_d are the reference's.</p>
<h4>Desired attitude rates</h4>
<p>The sliding surfaces (25) use the error rate deta_e = deta_d - deta. The ACM gives no
derivative, so deta_d is the ACM demand through a filtered derivative (time constant
tauRate), set to zero while ATCGP holds the desired attitude at zero (the jumps of eta_d' at
z_cg are not differentiated). The filter states start at 0: a demand present at t = 0 gives a
transient of a few tauRate, harmless on the ground where ATCGP holds the output at zero.</p>
</html>"));
end CGPlanner;
