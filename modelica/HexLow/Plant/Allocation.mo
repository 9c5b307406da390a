within HexLow.Plant;
block Allocation "Control allocation U -> squared rotor speeds through the pseudo-inverse of the mixer K (eq 2), with rotor limits"
  parameter HexLow.Parameters.Table1 par "Vehicle parameters (Table 1)" annotation(Dialog(group="Vehicle"));
  parameter Boolean limitRotors = true
    "= true, if the squared rotor speeds are limited to [omegaMin^2, omegaMax^2] (no negative thrust)"
    annotation(Evaluate=true, Dialog(group="Rotor limits"));
  parameter Boolean prioritize = false
    "= true, if the limits keep the thrust first, then roll and pitch, then yaw (each scaled to fit); = false: each squared speed is clipped alone"
    annotation(Evaluate=true, Dialog(group="Rotor limits"));
  parameter Real omegaMin(unit="rad/s", min=0) = 0 "Smallest rotor speed" annotation(Dialog(group="Rotor limits"));
  parameter Real omegaMax(unit="rad/s", min=0) = 450
    "Largest rotor speed (450 rad/s: 22.8 N per rotor, 2.7 times the hover thrust)"
    annotation(Dialog(group="Rotor limits"));
  parameter Real M[4,6] = {{1, 1, 1, 1, 1, 1},
      {-0.5, -1, -0.5, 0.5, 1, 0.5},
      {sqrt(3)/2, 0, -sqrt(3)/2, -sqrt(3)/2, 0, sqrt(3)/2},
      {-1, 1, -1, 1, -1, 1}}
    "Sign and lever pattern of K (eq 2, rows: lift, roll, pitch, yaw; arms 60 degrees apart)";
  final parameter Real K[4,6] = diagonal({par.kT, par.kT*par.l, par.kT*par.l, par.kQ})*M
    "Mixer K of eq (2): u = K*omega^2";
  final parameter Real Kinv[6,4] = transpose(M)*diagonal({1/(6*par.kT), 1/(3*par.kT*par.l), 1/(3*par.kT*par.l),
      1/(6*par.kQ)})
    "Pseudo-inverse K+ of K: M*M' = diag(6, 3, 3, 6), so K+ = M'*diag(1/(6 kT), 1/(3 kT l), 1/(3 kT l), 1/(6 kQ))";

  HexLow.Interfaces.RealInput U1(unit="N") "Total thrust command"
    annotation(Placement(transformation(origin={-110,67.5}, extent={{-10,-10},{10,10}})));
  HexLow.Interfaces.RealInput U2(unit="N.m") "Roll torque command"
    annotation(Placement(transformation(origin={-110,22.5}, extent={{-10,-10},{10,10}})));
  HexLow.Interfaces.RealInput U3(unit="N.m") "Pitch torque command"
    annotation(Placement(transformation(origin={-110,-22.5}, extent={{-10,-10},{10,10}})));
  HexLow.Interfaces.RealInput U4(unit="N.m") "Yaw torque command"
    annotation(Placement(transformation(origin={-110,-67.5}, extent={{-10,-10},{10,10}})));
  HexLow.Interfaces.RealOutput omegaSqCmd[6](each unit="rad2/s2") "Squared rotor speeds K+*u, before the limits"
    annotation(Placement(transformation(origin={110,75}, extent={{-10,-10},{10,10}})));
  HexLow.Interfaces.RealOutput omegaSq[6](each unit="rad2/s2") "Squared rotor speeds after the limits"
    annotation(Placement(transformation(origin={110,45}, extent={{-10,-10},{10,10}})));
  HexLow.Interfaces.RealOutput T(unit="N") "Total thrust produced, row 1 of K*omegaSq"
    annotation(Placement(transformation(origin={110,15}, extent={{-10,-10},{10,10}})));
  HexLow.Interfaces.RealOutput tauRoll(unit="N.m") "Roll torque produced, row 2 of K*omegaSq"
    annotation(Placement(transformation(origin={110,-15}, extent={{-10,-10},{10,10}})));
  HexLow.Interfaces.RealOutput tauPitch(unit="N.m") "Pitch torque produced, row 3 of K*omegaSq"
    annotation(Placement(transformation(origin={110,-45}, extent={{-10,-10},{10,10}})));
  HexLow.Interfaces.RealOutput tauYaw(unit="N.m") "Yaw torque produced, row 4 of K*omegaSq"
    annotation(Placement(transformation(origin={110,-75}, extent={{-10,-10},{10,10}})));
  Real u[4](unit={"N", "N.m", "N.m", "N.m"}) "K*omegaSq: thrust and the three torques";
  Real omegaSqThrust(unit="rad2/s2") "Squared speed of every rotor for the thrust alone, limited (priority 1)";
  Real dRollPitch[6](each unit="rad2/s2") "Change of the squared speeds for the roll and pitch torques, Kinv*[0, U2, U3, 0]";
  Real dYaw[6](each unit="rad2/s2") "Change of the squared speeds for the yaw torque, Kinv*[0, 0, 0, U4]";
  Real omegaSqPrioritized[6](each unit="rad2/s2") "Squared speeds limited with priorities (thrust, roll/pitch, yaw)";
equation
  assert(omegaMax > omegaMin, "HexLow.Plant.Allocation: omegaMax must be larger than omegaMin");
  // prioritized limits (computed in any case, used only with prioritize = true)
  omegaSqThrust = HexLow.Functions.clamp(Kinv[1,1]*U1, omegaMin^2, omegaMax^2);
  dRollPitch = Kinv[:, 2]*U2 + Kinv[:, 3]*U3;
  dYaw = Kinv[:, 4]*U4;
  for i in 1:6 loop
    omegaSqPrioritized[i] = HexLow.Functions.prioritizedSpeedSq(omegaSqThrust,
      dRollPitch[1], dRollPitch[2], dRollPitch[3], dRollPitch[4], dRollPitch[5], dRollPitch[6],
      dYaw[1], dYaw[2], dYaw[3], dYaw[4], dYaw[5], dYaw[6], omegaMin^2, omegaMax^2, i);
  end for;
  omegaSqCmd = Kinv*{U1, U2, U3, U4};
  for i in 1:6 loop
    omegaSq[i] = if not limitRotors then omegaSqCmd[i]
      elseif prioritize then omegaSqPrioritized[i]
      else min(max(omegaSqCmd[i], omegaMin^2), omegaMax^2);
  end for;
  u = K*omegaSq;
  T = u[1];
  tauRoll = u[2];
  tauPitch = u[3];
  tauYaw = u[4];
  annotation(Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Rectangle(extent={{-100,100},{100,-100}}, lineColor={0,0,127}, fillColor={255,255,255},
        fillPattern=FillPattern.Solid),
      Text(extent={{-150,150},{150,122}}, textString="%name", textColor={0,0,255}),
      Text(extent={{-90,60},{90,-60}}, textString="U -> K+ -> w^2", textColor={0,0,127})}),
    Documentation(info="<html>
<p>Rows of K as printed in eq (2). The fourth row's sign is the reverse of eq (1)'s
(-1)^(i+1); since the same K is used here and in the plant, the choice is immaterial.
The rows of the pattern M are orthogonal (M*M' = diag(6, 3, 3, 6)), so the Moore-Penrose
pseudo-inverse has the closed form given in <code>Kinv</code> and K*Kinv is the 4x4 identity.</p>
<p>With <code>limitRotors = true</code> each squared speed is clipped to
[omegaMin^2, omegaMax^2] (element-wise, no re-allocation), so thrust is never negative; with
<code>limitRotors = false</code> the allocation is linear, as in the paper's simulations, and may
ask for negative squared speeds. With <code>limitRotors = prioritize = true</code> (the consistent vehicle,
<code>Parameters.Table1.consistent</code>) the limits keep a priority instead: the thrust's equal share
of every rotor, clipped to the range, comes first; of the roll/pitch demand the largest share
a in [0, 1] that keeps every rotor in range is added (the torque's direction is kept, its size
reduced); of the yaw demand the largest share that fits in what is left. So a saturated rotor
costs yaw authority before roll/pitch, and roll/pitch before thrust, as a flight controller's
mixer does (the yaw torque of drag is the weakest and least urgent). <code>T</code>, <code>tauRoll</code>, <code>tauPitch</code>, <code>tauYaw</code> are what the rotors then produce.</p>
</html>"));
end Allocation;
