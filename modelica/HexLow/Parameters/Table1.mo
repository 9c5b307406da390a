within HexLow.Parameters;
record Table1 "Hexacopter parameters of Table 1"
  import HexLow.Constants.pi;
  parameter Real m(unit="kg", min=0) = 5.2 "Mass of the platform";
  parameter Real l(unit="m", min=0) = 0.48 "Length of each arm";
  parameter Boolean consistent = false
    "= true, if the physically consistent vehicle (inertia from the geometry, rotor lag, prioritized rotor limits) replaces Table 1's idealised one"
    annotation(Evaluate=true, Dialog(group="Vehicle switch"));
  final parameter Real Ix(unit="kg.m2", min=0) = if consistent then IxConsistent else 5.6e-3
    "Moment of inertia around the body x-axis (Table 1: 5.6e-3)";
  final parameter Real Iy(unit="kg.m2", min=0) = if consistent then IyConsistent else 5.6e-3
    "Moment of inertia around the body y-axis (Table 1: 5.6e-3)";
  final parameter Real Iz(unit="kg.m2", min=0) = if consistent then IzConsistent else 9.1e-3
    "Moment of inertia around the body z-axis (Table 1: 9.1e-3)";
  final parameter Real tauRotor(unit="s", min=0) = if consistent then tauRotorConsistent else 0
    "Time constant of the first-order lag of each rotor speed (0: the speed follows its command at once, as in the paper)";
  parameter Real mRotorSet(unit="kg", min=0) = 0.22
    "Consistent vehicle: motor, propeller, ESC and mount of one rotor, a point mass at the arm tip"
    annotation(Dialog(group="Consistent vehicle"));
  parameter Real mArm(unit="kg", min=0) = 0.08
    "Consistent vehicle: one arm tube, a uniform rod from the centre to the rotor" annotation(Dialog(group="Consistent vehicle"));
  parameter Real wCore(unit="m", min=0) = 0.25
    "Consistent vehicle: width and length of the central body (battery, electronics, frame plates), a square cuboid"
    annotation(Dialog(group="Consistent vehicle"));
  parameter Real hCore(unit="m", min=0) = 0.15 "Consistent vehicle: height of the central body"
    annotation(Dialog(group="Consistent vehicle"));
  parameter Real tauRotorConsistent(unit="s", min=0) = 0.03
    "Consistent vehicle: rotor-speed time constant (motor and 0.42 m propeller, 20-50 ms at this size)"
    annotation(Dialog(group="Consistent vehicle"));
  final parameter Real mCore(unit="kg") = m - 6*(mRotorSet + mArm)
    "Consistent vehicle: mass of the central body, the rest of m (derived)";
  final parameter Real IxConsistent(unit="kg.m2") = 3*mRotorSet*l^2 + mArm*l^2 + mCore*(wCore^2 + hCore^2)/12
    "Consistent vehicle: inertia about x, six rotor sets at 60 deg spacing (sum of sin^2 = 3), six rods, the body (derived)";
  final parameter Real IyConsistent(unit="kg.m2") = IxConsistent
    "Consistent vehicle: inertia about y, equal to Ix by the six-fold symmetry (derived)";
  final parameter Real IzConsistent(unit="kg.m2") = 6*mRotorSet*l^2 + 2*mArm*l^2 + mCore*2*wCore^2/12
    "Consistent vehicle: inertia about z (derived)";
  parameter Real kT(unit="N.s2/rad2", min=0) = 1.126e-4
    "Rotor thrust coefficient k_T of eq (1), F = k_T*omega^2 (Table 1 value labelled C_Q)";
  parameter Real kQ(unit="N.m.s2/rad2", min=0) = 2.365e-5
    "Rotor drag-torque coefficient k_Q of eq (1), M = k_Q*omega^2 (Table 1 value labelled C_T)";
  parameter Real r(unit="m", min=0) = 0.21 "Propeller radius";
  parameter Real rho(unit="kg/m3", min=0) = 1.2 "Air density";
  parameter Real g(unit="m/s2", min=0) = 9.81 "Acceleration of gravity";
  parameter Real z_cg(unit="m", min=0) = 2 "Near-ground threshold distance";
  final parameter Real cT(unit="1") = kT/(rho*r^4*pi)
    "Dimensionless thrust coefficient c_T = k_T/(rho*r^4*pi) implied by k_T (derived)";
  final parameter Real cQ(unit="1") = kQ/(rho*r^5*pi)
    "Dimensionless torque coefficient c_Q = k_Q/(rho*r^5*pi) implied by k_Q (derived)";
  annotation(Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Rectangle(extent={{-100,50},{100,-100}}, lineColor={0,0,0}, fillColor={255,255,127}, fillPattern=FillPattern.Solid),
      Rectangle(extent={{-100,100},{100,50}}, lineColor={0,0,0}, fillColor={215,215,215}, fillPattern=FillPattern.Solid),
      Line(points={{-100,0},{100,0}}, color={0,0,0}),
      Line(points={{-100,-50},{100,-50}}, color={0,0,0}),
      Line(points={{0,50},{0,-100}}, color={0,0,0}),
      Text(extent={{-90,95},{90,55}}, textString="Table 1", textColor={0,0,0}),
      Text(extent={{-150,150},{150,110}}, textString="%name", textColor={0,0,255})}),
    Documentation(info="<html>
<p>Table 1 of the paper, in SI units. The two propeller coefficients are used as the
dimensional coefficients k_T and k_Q of eq (1): read as the dimensionless c_T of
k_T = c_T*rho*r^4*pi, either printed value gives a hover speed of 3 200 to 7 000 rad/s (blade
tip faster than sound). As dimensional coefficients the hover speed is 275 rad/s and
k_Q/k_T = 0.21 m = r. Table 1's labels (C_Q for the thrust value, C_T for the torque value)
are swapped against eq (1); the value 1.126e-4 is taken for thrust because thrust must be
the larger of the two. The implied dimensionless c_T and c_Q are given for reference.</p>
<h4>Two vehicles, one switch</h4>
<p>With <code>consistent = false</code> (default) the record is Table 1 as printed: the paper's
idealised vehicle, with rotors that follow their command at once. Its inertia (Ix = 5.6e-3 kg m^2)
is about 35 times below what the stated geometry gives. With <code>consistent = true</code> the
inertia is derived from the geometry (six rotor sets of <code>mRotorSet</code> at the tips of
<code>l</code> = 0.48 m arms, six arm tubes, the rest of the 5.2 kg in a central cuboid):
Ix = Iy = 0.195, Iz = 0.376 kg m^2 with the defaults (derivation in docs/paper-notes.md), and each
rotor speed lags its command with <code>tauRotor</code> = 30 ms; the plant then also limits the rotor speeds
with priorities (thrust, then roll and pitch, then yaw, see <code>Plant.Allocation</code>).
Mass, arm length and the rotor coefficients are the same for both vehicles.
Every block that carries the record must get the same switch (in a co-simulation: the plant,
the planner and the controller).</p>
</html>"));
end Table1;
