within HexLow.Plant;
block Hexacopter "Six-rotor rigid body (eq 1-6) with rotor allocation, disturbance inputs, wind drag and continuous ground contact"
  import HexLow.Constants.pi;
  parameter HexLow.Parameters.Table1 par "Vehicle parameters (Table 1)" annotation(Dialog(group="Vehicle"));
  parameter Boolean limitRotors = true
    "= true, if the rotor speeds are limited to [omegaMin, omegaMax] (no negative thrust)"
    annotation(Evaluate=true, Dialog(group="Rotors"));
  final parameter Real omegaMin(unit="rad/s", min=0) = if par.consistent then 100 else 0
    "Smallest rotor speed (the consistent vehicle: the ESCs' idle speed, 100 rad/s, 1.1 N per rotor; Table 1: 0)"
    annotation(Dialog(group="Rotors"));
  parameter Real omegaMax(unit="rad/s", min=0) = 450 "Largest rotor speed" annotation(Dialog(group="Rotors"));
  parameter Boolean sensorNoise = false
    "= true, if white noise of standard deviation sigmaRate is added to the Euler-rate outputs (rate gyros)"
    annotation(Evaluate=true, Dialog(group="Sensor noise"));
  parameter Real sigmaRate(unit="rad/s", min=0) = 0.005
    "Standard deviation of the rate-gyro noise on phi_dot, theta_dot, psi_dot" annotation(Dialog(group="Sensor noise"));
  parameter Real noiseInterval(unit="s", min=1e-6) = 1e-3
    "Sample interval of the rate-gyro noise (held between samples)" annotation(Dialog(group="Sensor noise"));
  parameter Integer noiseSeed = 1 "Seed of the rate-gyro noise: the same seed gives the same noise"
    annotation(Dialog(group="Sensor noise"));
  parameter Real hGear(unit="m", min=0) = 0.35
    "Height of the body origin (centre of gravity) above the ground when resting level"
    annotation(Dialog(group="Geometry"));
  parameter Real hRotor(unit="m") = 0.10 "Height of the rotor plane above the body origin"
    annotation(Dialog(group="Geometry"));
  parameter Real tiltOverturn(unit="rad", displayUnit="deg", min=0, max=pi) = pi/3
    "Tilt angle acos(cos(phi)*cos(theta)) beyond which the vehicle counts as overturned (60 deg)"
    annotation(Dialog(group="Geometry"));
  parameter Real cDrag(unit="kg/s", min=0) = 0.6
    "Linear horizontal drag coefficient, F = cDrag*(wind - v)" annotation(Dialog(group="Aerodynamics"));
  parameter Real omegaContact(unit="rad/s", min=1) = 100
    "Natural frequency of the vertical landing-gear spring under the full weight" annotation(Dialog(group="Ground contact"));
  parameter Real zetaContact(unit="1", min=0) = 1
    "Damping ratio of the vertical landing-gear spring at rest under the full weight" annotation(Dialog(group="Ground contact"));
  parameter Real tauFriction(unit="s", min=1e-4) = 0.05
    "Time constant of the horizontal ground friction at full weight on the gear" annotation(Dialog(group="Ground contact"));
  parameter Real omegaGround(unit="rad/s", min=0) = 150
    "Natural frequency of the roll/pitch support of the landing gear at full weight" annotation(Dialog(group="Ground contact"));
  parameter Real zetaGround(unit="1", min=0) = 1 "Damping ratio of the landing-gear support" annotation(Dialog(group="Ground contact"));
  parameter Real x0(unit="m") = 0 "Initial x position" annotation(Dialog(group="Initialization"));
  parameter Real y0(unit="m") = 0 "Initial y position" annotation(Dialog(group="Initialization"));
  parameter Real z0(unit="m", min=0) = 0 "Initial altitude (0: resting on the ground)" annotation(Dialog(group="Initialization"));
  parameter Real vz0(unit="m/s") = 0 "Initial vertical velocity" annotation(Dialog(group="Initialization"));
  parameter Real phi0(unit="rad", displayUnit="deg") = 0 "Initial roll angle" annotation(Dialog(group="Initialization"));
  parameter Real theta0(unit="rad", displayUnit="deg") = 0 "Initial pitch angle" annotation(Dialog(group="Initialization"));
  parameter Real psi0(unit="rad", displayUnit="deg") = 0 "Initial yaw angle" annotation(Dialog(group="Initialization"));
  final parameter Real zTouch(unit="m") = par.g/omegaContact^2
    "Altitude at which the gear touches the ground: its spring carries the full weight at z = 0 (derived)";
  final parameter Real aContact(unit="s/m") = 2*zetaContact*omegaContact/par.g
    "Hunt-Crossley damping factor of the gear spring (derived from zetaContact)";
  final parameter Real kGround(unit="N.m/rad") = par.Ix*omegaGround^2 "Roll/pitch stiffness of the landing gear (derived)";
  final parameter Real cGround(unit="N.m.s/rad") = 2*zetaGround*par.Ix*omegaGround "Roll/pitch damping of the landing gear (derived)";
  final parameter Real cGroundYaw(unit="N.m.s/rad") = 2*zetaGround*par.Iz*omegaGround "Yaw damping of the landing gear (derived)";
  final parameter Real omegaStart(unit="rad/s") = if z0 > 0 then sqrt(par.m*par.g/(6*par.kT)) else 0
    "Initial rotor speed of the rotor lag: hover speed when starting in the air, 0 on the ground (derived)";

  HexLow.Interfaces.RealInput U1(unit="N", start=0) "Total thrust command"
    annotation(Placement(transformation(origin={-110,67.5}, extent={{-10,-10},{10,10}})));
  HexLow.Interfaces.RealInput U2(unit="N.m", start=0) "Roll torque command"
    annotation(Placement(transformation(origin={-110,22.5}, extent={{-10,-10},{10,10}})));
  HexLow.Interfaces.RealInput U3(unit="N.m", start=0) "Pitch torque command"
    annotation(Placement(transformation(origin={-110,-22.5}, extent={{-10,-10},{10,10}})));
  HexLow.Interfaces.RealInput U4(unit="N.m", start=0) "Yaw torque command"
    annotation(Placement(transformation(origin={-110,-67.5}, extent={{-10,-10},{10,10}})));
  HexLow.Interfaces.RealInput d_z(unit="N", start=0) "Disturbance force along the thrust axis (d_z of eq 5)"
    annotation(Placement(transformation(origin={-75,110}, extent={{-10,-10},{10,10}}, rotation=270)));
  HexLow.Interfaces.RealInput d_phi(unit="N.m", start=0) "Disturbance torque about the body x-axis (eq 6)"
    annotation(Placement(transformation(origin={-45,110}, extent={{-10,-10},{10,10}}, rotation=270)));
  HexLow.Interfaces.RealInput d_theta(unit="N.m", start=0) "Disturbance torque about the body y-axis (eq 6)"
    annotation(Placement(transformation(origin={-15,110}, extent={{-10,-10},{10,10}}, rotation=270)));
  HexLow.Interfaces.RealInput d_psi(unit="N.m", start=0) "Disturbance torque about the body z-axis (eq 6)"
    annotation(Placement(transformation(origin={15,110}, extent={{-10,-10},{10,10}}, rotation=270)));
  HexLow.Interfaces.RealInput wind_x(unit="m/s", start=0) "Wind velocity along x (drag input)"
    annotation(Placement(transformation(origin={45,110}, extent={{-10,-10},{10,10}}, rotation=270)));
  HexLow.Interfaces.RealInput wind_y(unit="m/s", start=0) "Wind velocity along y (drag input)"
    annotation(Placement(transformation(origin={75,110}, extent={{-10,-10},{10,10}}, rotation=270)));

  HexLow.Interfaces.RealOutput x(unit="m", start=x0, fixed=true) "Position x (inertial frame)"
    annotation(Placement(transformation(origin={106,82.5}, extent={{-6,-6},{6,6}})));
  HexLow.Interfaces.RealOutput y(unit="m", start=y0, fixed=true) "Position y (inertial frame)"
    annotation(Placement(transformation(origin={106,67.5}, extent={{-6,-6},{6,6}})));
  HexLow.Interfaces.RealOutput z(unit="m", start=z0, fixed=true) "Altitude, positive up; 0 when resting on the ground"
    annotation(Placement(transformation(origin={106,52.5}, extent={{-6,-6},{6,6}})));
  HexLow.Interfaces.RealOutput vx(unit="m/s", start=0, fixed=true) "Velocity along x"
    annotation(Placement(transformation(origin={106,37.5}, extent={{-6,-6},{6,6}})));
  HexLow.Interfaces.RealOutput vy(unit="m/s", start=0, fixed=true) "Velocity along y"
    annotation(Placement(transformation(origin={106,22.5}, extent={{-6,-6},{6,6}})));
  HexLow.Interfaces.RealOutput vz(unit="m/s", start=vz0, fixed=true) "Vertical velocity, positive up"
    annotation(Placement(transformation(origin={106,7.5}, extent={{-6,-6},{6,6}})));
  HexLow.Interfaces.RealOutput phi(unit="rad", displayUnit="deg", start=phi0, fixed=true) "Roll angle (ZYX Euler)"
    annotation(Placement(transformation(origin={106,-7.5}, extent={{-6,-6},{6,6}})));
  HexLow.Interfaces.RealOutput theta(unit="rad", displayUnit="deg", start=theta0, fixed=true) "Pitch angle (ZYX Euler)"
    annotation(Placement(transformation(origin={106,-22.5}, extent={{-6,-6},{6,6}})));
  HexLow.Interfaces.RealOutput psi(unit="rad", displayUnit="deg", start=psi0, fixed=true) "Yaw angle (ZYX Euler)"
    annotation(Placement(transformation(origin={106,-37.5}, extent={{-6,-6},{6,6}})));
  HexLow.Interfaces.RealOutput p(unit="rad/s", start=0, fixed=true) "Body roll rate"
    annotation(Placement(transformation(origin={-80,-108}, extent={{-8,-8},{8,8}}, rotation=270)));
  HexLow.Interfaces.RealOutput q(unit="rad/s", start=0, fixed=true) "Body pitch rate"
    annotation(Placement(transformation(origin={-60,-108}, extent={{-8,-8},{8,8}}, rotation=270)));
  HexLow.Interfaces.RealOutput r(unit="rad/s", start=0, fixed=true) "Body yaw rate"
    annotation(Placement(transformation(origin={-40,-108}, extent={{-8,-8},{8,8}}, rotation=270)));
  HexLow.Interfaces.RealOutput phi_dot(unit="rad/s") "Roll Euler-angle rate (AVC)"
    annotation(Placement(transformation(origin={106,-52.5}, extent={{-6,-6},{6,6}})));
  HexLow.Interfaces.RealOutput theta_dot(unit="rad/s") "Pitch Euler-angle rate (AVC)"
    annotation(Placement(transformation(origin={106,-67.5}, extent={{-6,-6},{6,6}})));
  HexLow.Interfaces.RealOutput psi_dot(unit="rad/s") "Yaw Euler-angle rate (AVC)"
    annotation(Placement(transformation(origin={106,-82.5}, extent={{-6,-6},{6,6}})));
  HexLow.Interfaces.RealOutput tipHeight(unit="m") "Height above ground of the lowest rotor-disc point"
    annotation(Placement(transformation(origin={-20,-108}, extent={{-8,-8},{8,8}}, rotation=270)));
  HexLow.Interfaces.BooleanOutput overturned
    "= true, if a rotor disc touches the ground or the tilt exceeds tiltOverturn"
    annotation(Placement(transformation(origin={80,-108}, extent={{-8,-8},{8,8}}, rotation=270)));
  HexLow.Interfaces.BooleanOutput onGround "= true, if the landing gear touches the ground (z < zTouch)"
    annotation(Placement(transformation(origin={60,-108}, extent={{-8,-8},{8,8}}, rotation=270)));
  HexLow.Interfaces.RealOutput normalForce(unit="N") "Ground reaction force"
    annotation(Placement(transformation(origin={0,-108}, extent={{-8,-8},{8,8}}, rotation=270)));
  HexLow.Interfaces.RealOutput thrust(unit="N") "Total rotor thrust produced"
    annotation(Placement(transformation(origin={20,-108}, extent={{-8,-8},{8,8}}, rotation=270)));
  HexLow.Interfaces.RealOutput omega[6](each unit="rad/s") "Rotor speeds"
    annotation(Placement(transformation(origin={40,-108}, extent={{-8,-8},{8,8}}, rotation=270)));
  Real omegaLag[6](each unit="rad/s", each start=omegaStart, each fixed=true)
    "Rotor speeds of the first-order lag (states; held constant and unused when par.tauRotor = 0)";
  Real torque[3](each unit="N.m") "Roll, pitch and yaw torques the rotors produce";
  Real etaDot[3](each unit="rad/s") "Euler-angle rates eta_dot = W^-1*Omega, without sensor noise";
  Real rateNoise[3](each unit="rad/s") "Rate-gyro noise added to the Euler-rate outputs (0 unless sensorNoise)";

  HexLow.Plant.Allocation alloc(par=par, limitRotors=limitRotors, prioritize=par.consistent, omegaMin=omegaMin,
    omegaMax=omegaMax)
    "Allocation of U to squared rotor speeds";
  Real R[3,3](each unit="1") "Rotation matrix body -> inertial, R = Rz(psi)*Ry(theta)*Rx(phi)";
  Real ax_free(unit="m/s2") "Acceleration along x without ground contact";
  Real ay_free(unit="m/s2") "Acceleration along y without ground contact";
  Real az_free(unit="m/s2") "Vertical acceleration without ground contact";
  Real az(unit="m/s2") "Vertical acceleration";
  Real weightOnGear(unit="1") "Share of the weight carried by the ground, in [0, 1]";
  Real tauGroundX(unit="N.m") "Ground support torque about the body x-axis";
  Real tauGroundY(unit="N.m") "Ground support torque about the body y-axis";
  Real tauGroundZ(unit="N.m") "Ground friction torque about the body z-axis";
  Real hubHeight[6](each unit="m") "Height above ground of each rotor hub";
  Real discDrop(unit="m") "Drop of the lowest rotor-disc point below its hub, r*sin(tilt)";
  Real tilt(unit="rad", displayUnit="deg") "Angle between body z-axis and vertical";
equation
  // allocation and rotors (eq 1, 2)
  alloc.U1 = U1;
  alloc.U2 = U2;
  alloc.U3 = U3;
  alloc.U4 = U4;
  // rotor dynamics: with par.tauRotor > 0 each speed lags its (limited) command,
  // tauRotor*der(omega) = omegaCmd - omega, and the rotors produce K*omega^2; with 0 they
  // produce the allocation's K*omegaSq at once (the paper's idealisation, bit for bit)
  for i in 1:6 loop
    der(omegaLag[i]) = if par.tauRotor > 0 then (sqrt(max(alloc.omegaSq[i], 0)) - omegaLag[i])/par.tauRotor else 0;
    omega[i] = if par.tauRotor > 0 then omegaLag[i] else sqrt(max(alloc.omegaSq[i], 0));
  end for;
  thrust = if par.tauRotor > 0 then alloc.K[1, :]*omega.^2 else alloc.T;
  torque[1] = if par.tauRotor > 0 then alloc.K[2, :]*omega.^2 else alloc.tauRoll;
  torque[2] = if par.tauRotor > 0 then alloc.K[3, :]*omega.^2 else alloc.tauPitch;
  torque[3] = if par.tauRotor > 0 then alloc.K[4, :]*omega.^2 else alloc.tauYaw;

  // attitude
  R[1,1] = cos(psi)*cos(theta);
  R[1,2] = cos(psi)*sin(theta)*sin(phi) - sin(psi)*cos(phi);
  R[1,3] = cos(psi)*sin(theta)*cos(phi) + sin(psi)*sin(phi);
  R[2,1] = sin(psi)*cos(theta);
  R[2,2] = sin(psi)*sin(theta)*sin(phi) + cos(psi)*cos(phi);
  R[2,3] = sin(psi)*sin(theta)*cos(phi) - cos(psi)*sin(phi);
  R[3,1] = -sin(theta);
  R[3,2] = cos(theta)*sin(phi);
  R[3,3] = cos(theta)*cos(phi);

  // translation (eq 5, thrust + d_z along the body z-axis, gravity down, linear drag)
  ax_free = ((thrust + d_z)*R[1,3] + cDrag*(wind_x - vx))/par.m;
  ay_free = ((thrust + d_z)*R[2,3] + cDrag*(wind_y - vy))/par.m;
  az_free = (thrust + d_z)*R[3,3]/par.m - par.g;

  // ground contact: a Hunt-Crossley gear spring, N = m*w^2*d*(1 - a*vz) >= 0 with the
  // compression d = max(zTouch - z, 0); continuous in z and vz (zero at touch), so that a
  // variable-step solver can rest on it (a force switched at z = 0 made CVode stall there)
  onGround = z < zTouch;
  normalForce = par.m*omegaContact^2*max(zTouch - z, 0)*max(1 - aContact*vz, 0);
  az = az_free + normalForce/par.m;
  weightOnGear = min(normalForce/(par.m*par.g), 1);
  der(x) = vx;
  der(y) = vy;
  der(z) = vz;
  der(vx) = ax_free - weightOnGear*vx/tauFriction;
  der(vy) = ay_free - weightOnGear*vy/tauFriction;
  der(vz) = az;

  // rotation (eq 3 in body axes) with the landing-gear support while weight is on it
  tauGroundX = -weightOnGear*(kGround*phi + cGround*p);
  tauGroundY = -weightOnGear*(kGround*theta + cGround*q);
  tauGroundZ = -weightOnGear*cGroundYaw*r;
  par.Ix*der(p) = (par.Iy - par.Iz)*q*r + torque[1] + d_phi + tauGroundX;
  par.Iy*der(q) = (par.Iz - par.Ix)*p*r + torque[2] + d_theta + tauGroundY;
  par.Iz*der(r) = (par.Ix - par.Iy)*p*q + torque[3] + d_psi + tauGroundZ;

  // Euler-angle kinematics (eq 4), the AVC: eta_dot = W^-1 * Omega
  etaDot[1] = p + (q*sin(phi) + r*cos(phi))*tan(theta);
  etaDot[2] = q*cos(phi) - r*sin(phi);
  etaDot[3] = (q*sin(phi) + r*cos(phi))/cos(theta);
  der(phi) = etaDot[1];
  der(theta) = etaDot[2];
  der(psi) = etaDot[3];
  // optional rate-gyro noise, sample number round(time/noiseInterval): a function of time alone
  for i in 1:3 loop
    rateNoise[i] = if sensorNoise then sigmaRate*HexLow.Functions.normalNoise(time, noiseInterval, noiseSeed, i) else 0;
  end for;
  phi_dot = etaDot[1] + rateNoise[1];
  theta_dot = etaDot[2] + rateNoise[2];
  psi_dot = etaDot[3] + rateNoise[3];

  // rotor-tip clearance and overturn
  for i in 1:6 loop
    hubHeight[i] = z + hGear - R[3,1]*par.l*alloc.M[3,i] + R[3,2]*par.l*alloc.M[2,i] + R[3,3]*hRotor;
  end for;
  discDrop = par.r*sqrt(max(1 - R[3,3]^2, 0));
  tipHeight = min(hubHeight) - discDrop;
  tilt = acos(min(max(R[3,3], -1), 1));
  overturned = tipHeight <= 0 or tilt > tiltOverturn;
  annotation(Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Rectangle(extent={{-100,100},{100,-100}}, lineColor={0,0,127}, fillColor={255,255,255},
        fillPattern=FillPattern.Solid),
      Text(extent={{-150,-122},{150,-150}}, textString="%name", textColor={0,0,255}),
      Line(points={{0,0},{50,0}}, color={95,95,95}, thickness=0.5),
      Ellipse(extent={{32,18},{68,-18}}, lineColor={0,0,127}, fillColor={215,230,255}, fillPattern=FillPattern.Solid),
      Line(points={{0,0},{25,43}}, color={95,95,95}, thickness=0.5),
      Ellipse(extent={{7,61},{43,25}}, lineColor={0,0,127}, fillColor={215,230,255}, fillPattern=FillPattern.Solid),
      Line(points={{0,0},{-25,43}}, color={95,95,95}, thickness=0.5),
      Ellipse(extent={{-43,61},{-7,25}}, lineColor={0,0,127}, fillColor={215,230,255}, fillPattern=FillPattern.Solid),
      Line(points={{0,0},{-50,0}}, color={95,95,95}, thickness=0.5),
      Ellipse(extent={{-68,18},{-32,-18}}, lineColor={0,0,127}, fillColor={215,230,255}, fillPattern=FillPattern.Solid),
      Line(points={{0,0},{-25,-43}}, color={95,95,95}, thickness=0.5),
      Ellipse(extent={{-43,-25},{-7,-61}}, lineColor={0,0,127}, fillColor={215,230,255}, fillPattern=FillPattern.Solid),
      Line(points={{0,0},{25,-43}}, color={95,95,95}, thickness=0.5),
      Ellipse(extent={{7,-25},{43,-61}}, lineColor={0,0,127}, fillColor={215,230,255}, fillPattern=FillPattern.Solid),
      Ellipse(extent={{-12,12},{12,-12}}, lineColor={95,95,95}, fillColor={95,95,95}, fillPattern=FillPattern.Solid),
      Line(points={{-90,-92},{90,-92}}, color={135,135,135})}),
    Documentation(info="<html>
<p>States: position x, y, z (z altitude, positive up), velocity vx, vy, vz in the inertial frame,
ZYX Euler angles phi, theta, psi and body rates p, q, r. The commands U pass through
<code>Allocation</code> (pseudo-inverse of K and rotor limits); the thrust and torques the rotors
then produce drive</p>
<ul>
<li>translation: m*a = R*[0, 0, T + d_z] - [0, 0, m*g] + cDrag*(wind - v) (eq 5 with the
disturbance d_z read as a force along the thrust axis, plus optional linear wind drag);</li>
<li>rotation: I*dOmega/dt + Omega x I*Omega = tau + d_eta (eq 3, d_eta in N.m about the body axes);</li>
<li>Euler-angle rates from the body rates (eq 4): these are the outputs
<code>phi_dot</code>, <code>theta_dot</code>, <code>psi_dot</code> (the paper's AVC).</li>
</ul>
<h4>Rotors and sensors</h4>
<p>The record's switch <code>par.consistent</code> selects the vehicle: with it, each rotor speed
follows its command (the square root of the limited squared speed) through a first-order lag of
time constant <code>par.tauRotor</code>, the rotors produce K*omega^2 from the lagged speeds, and the
allocation limits the rotor speeds with priorities (thrust, roll/pitch, yaw). With Table 1 as
printed (<code>consistent = false</code>, <code>tauRotor = 0</code>) the rotors produce the
allocation's output at once and the limits clip each rotor alone, as before; the six lag states
then stay constant. The lag starts at the hover speed when the vehicle starts in the air
(<code>z0 &gt; 0</code>). With <code>sensorNoise = true</code> the Euler-rate outputs (the AVC, what
a rate gyro measures) carry white noise of standard deviation <code>sigmaRate</code>, a new
sample every <code>noiseInterval</code>, determined by <code>noiseSeed</code> and the time alone;
the attitude itself integrates the noise-free rates <code>etaDot</code>. Off by default.</p>
<h4>Ground contact</h4>
<p>Continuous, without events. The landing gear is a vertical spring with Hunt-Crossley
damping: below zTouch = g/omegaContact^2 (1 mm) the ground pushes with
N = m*omegaContact^2*d*max(1 - aContact*vz, 0), d = zTouch - z, never pulls, so that the
resting vehicle carries its weight at exactly z = 0, with damping ratio <code>zetaContact</code>
there. The force is zero at touch and continuous in z and vz: a variable-step solver (CVode in
Model Exchange) settles on it instead of stalling on a switched force. A 3 m free fall
compresses the gear by about 9 mm. With the weight share
N/(m*g), the landing gear also resists horizontal sliding (<code>tauFriction</code>) and holds the
attitude level (stiffness and damping of natural frequency <code>omegaGround</code>); as the
thrust takes the weight, these supports fade out, so the vehicle takes off smoothly. The
fastest eigenvalues are omegaContact = 100 rad/s (about 1 800 1/s of damping at a hard impact)
and omegaGround = 150 rad/s: a fixed-step RK4
needs an internal step of 1e-3 s or smaller (1e-4 s recommended with the harsh disturbances).</p>
<h4>Clearance</h4>
<p>Rotor hubs sit at the arm ends (positions from the pattern of K, radius l) at height
<code>hRotor</code> above the body origin, which is <code>hGear</code> above the ground when
resting. <code>tipHeight</code> is the lowest point of the six rotor discs (radius r).
<code>overturned</code> is true while a rotor disc touches the ground (tipHeight &le; 0) or the tilt
exceeds <code>tiltOverturn</code> (60 degrees); it is not latched.</p>
</html>"));
end Hexacopter;
