within HexLow.Sources;
block Reference "Trajectory through 8 waypoints (time, x, y, z, psi), quintic and at rest at every waypoint"
  parameter Real t1(unit="s") = 0 "Time of waypoint 1" annotation(Dialog(group="Waypoint 1"));
  parameter Real t2(unit="s") = 6 "Time of waypoint 2" annotation(Dialog(group="Waypoint 2"));
  parameter Real t3(unit="s") = 1000 "Time of waypoint 3" annotation(Dialog(group="Waypoint 3"));
  parameter Real t4(unit="s") = 1001 "Time of waypoint 4" annotation(Dialog(group="Waypoint 4"));
  parameter Real t5(unit="s") = 1002 "Time of waypoint 5" annotation(Dialog(group="Waypoint 5"));
  parameter Real t6(unit="s") = 1003 "Time of waypoint 6" annotation(Dialog(group="Waypoint 6"));
  parameter Real t7(unit="s") = 1004 "Time of waypoint 7" annotation(Dialog(group="Waypoint 7"));
  parameter Real t8(unit="s") = 1005 "Time of waypoint 8" annotation(Dialog(group="Waypoint 8"));
  parameter Real x1(unit="m") = 0 "x position at waypoint 1" annotation(Dialog(group="Waypoint 1"));
  parameter Real x2(unit="m") = 0 "x position at waypoint 2" annotation(Dialog(group="Waypoint 2"));
  parameter Real x3(unit="m") = 0 "x position at waypoint 3" annotation(Dialog(group="Waypoint 3"));
  parameter Real x4(unit="m") = 0 "x position at waypoint 4" annotation(Dialog(group="Waypoint 4"));
  parameter Real x5(unit="m") = 0 "x position at waypoint 5" annotation(Dialog(group="Waypoint 5"));
  parameter Real x6(unit="m") = 0 "x position at waypoint 6" annotation(Dialog(group="Waypoint 6"));
  parameter Real x7(unit="m") = 0 "x position at waypoint 7" annotation(Dialog(group="Waypoint 7"));
  parameter Real x8(unit="m") = 0 "x position at waypoint 8" annotation(Dialog(group="Waypoint 8"));
  parameter Real y1(unit="m") = 0 "y position at waypoint 1" annotation(Dialog(group="Waypoint 1"));
  parameter Real y2(unit="m") = 0 "y position at waypoint 2" annotation(Dialog(group="Waypoint 2"));
  parameter Real y3(unit="m") = 0 "y position at waypoint 3" annotation(Dialog(group="Waypoint 3"));
  parameter Real y4(unit="m") = 0 "y position at waypoint 4" annotation(Dialog(group="Waypoint 4"));
  parameter Real y5(unit="m") = 0 "y position at waypoint 5" annotation(Dialog(group="Waypoint 5"));
  parameter Real y6(unit="m") = 0 "y position at waypoint 6" annotation(Dialog(group="Waypoint 6"));
  parameter Real y7(unit="m") = 0 "y position at waypoint 7" annotation(Dialog(group="Waypoint 7"));
  parameter Real y8(unit="m") = 0 "y position at waypoint 8" annotation(Dialog(group="Waypoint 8"));
  parameter Real z1(unit="m") = 0 "Altitude at waypoint 1" annotation(Dialog(group="Waypoint 1"));
  parameter Real z2(unit="m") = 5 "Altitude at waypoint 2" annotation(Dialog(group="Waypoint 2"));
  parameter Real z3(unit="m") = 5 "Altitude at waypoint 3" annotation(Dialog(group="Waypoint 3"));
  parameter Real z4(unit="m") = 5 "Altitude at waypoint 4" annotation(Dialog(group="Waypoint 4"));
  parameter Real z5(unit="m") = 5 "Altitude at waypoint 5" annotation(Dialog(group="Waypoint 5"));
  parameter Real z6(unit="m") = 5 "Altitude at waypoint 6" annotation(Dialog(group="Waypoint 6"));
  parameter Real z7(unit="m") = 5 "Altitude at waypoint 7" annotation(Dialog(group="Waypoint 7"));
  parameter Real z8(unit="m") = 5 "Altitude at waypoint 8" annotation(Dialog(group="Waypoint 8"));
  parameter Real psi1(unit="rad", displayUnit="deg") = 0 "Yaw at waypoint 1" annotation(Dialog(group="Waypoint 1"));
  parameter Real psi2(unit="rad", displayUnit="deg") = 0 "Yaw at waypoint 2" annotation(Dialog(group="Waypoint 2"));
  parameter Real psi3(unit="rad", displayUnit="deg") = 0 "Yaw at waypoint 3" annotation(Dialog(group="Waypoint 3"));
  parameter Real psi4(unit="rad", displayUnit="deg") = 0 "Yaw at waypoint 4" annotation(Dialog(group="Waypoint 4"));
  parameter Real psi5(unit="rad", displayUnit="deg") = 0 "Yaw at waypoint 5" annotation(Dialog(group="Waypoint 5"));
  parameter Real psi6(unit="rad", displayUnit="deg") = 0 "Yaw at waypoint 6" annotation(Dialog(group="Waypoint 6"));
  parameter Real psi7(unit="rad", displayUnit="deg") = 0 "Yaw at waypoint 7" annotation(Dialog(group="Waypoint 7"));
  parameter Real psi8(unit="rad", displayUnit="deg") = 0 "Yaw at waypoint 8" annotation(Dialog(group="Waypoint 8"));
  final parameter Real tw[8](each unit="s") = {t1, t2, t3, t4, t5, t6, t7, t8} "Time of waypoints (derived)";
  final parameter Real xw[8](each unit="m") = {x1, x2, x3, x4, x5, x6, x7, x8} "x position at waypoints (derived)";
  final parameter Real yw[8](each unit="m") = {y1, y2, y3, y4, y5, y6, y7, y8} "y position at waypoints (derived)";
  final parameter Real zw[8](each unit="m") = {z1, z2, z3, z4, z5, z6, z7, z8} "Altitude at waypoints (derived)";
  final parameter Real psiw[8](each unit="rad", each displayUnit="deg") = {psi1, psi2, psi3, psi4, psi5, psi6, psi7, psi8} "Yaw at waypoints (derived)";

  HexLow.Interfaces.RealOutput x_ref(unit="m") "Reference x position"
    annotation(Placement(transformation(origin={106.5,81.8}, extent={{-6.5,-6.5},{6.5,6.5}})));
  HexLow.Interfaces.RealOutput y_ref(unit="m") "Reference y position"
    annotation(Placement(transformation(origin={106.5,65.5}, extent={{-6.5,-6.5},{6.5,6.5}})));
  HexLow.Interfaces.RealOutput z_ref(unit="m") "Reference altitude"
    annotation(Placement(transformation(origin={106.5,49.1}, extent={{-6.5,-6.5},{6.5,6.5}})));
  HexLow.Interfaces.RealOutput psi_ref(unit="rad", displayUnit="deg") "Reference yaw"
    annotation(Placement(transformation(origin={106.5,32.7}, extent={{-6.5,-6.5},{6.5,6.5}})));
  HexLow.Interfaces.RealOutput vx_ref(unit="m/s") "Reference velocity along x"
    annotation(Placement(transformation(origin={106.5,16.4}, extent={{-6.5,-6.5},{6.5,6.5}})));
  HexLow.Interfaces.RealOutput vy_ref(unit="m/s") "Reference velocity along y"
    annotation(Placement(transformation(origin={106.5,0}, extent={{-6.5,-6.5},{6.5,6.5}})));
  HexLow.Interfaces.RealOutput vz_ref(unit="m/s") "Reference vertical velocity"
    annotation(Placement(transformation(origin={106.5,-16.4}, extent={{-6.5,-6.5},{6.5,6.5}})));
  HexLow.Interfaces.RealOutput psi_dot_ref(unit="rad/s") "Reference yaw rate"
    annotation(Placement(transformation(origin={106.5,-32.7}, extent={{-6.5,-6.5},{6.5,6.5}})));
  HexLow.Interfaces.RealOutput ax_ref(unit="m/s2") "Reference acceleration along x"
    annotation(Placement(transformation(origin={106.5,-49.1}, extent={{-6.5,-6.5},{6.5,6.5}})));
  HexLow.Interfaces.RealOutput ay_ref(unit="m/s2") "Reference acceleration along y"
    annotation(Placement(transformation(origin={106.5,-65.5}, extent={{-6.5,-6.5},{6.5,6.5}})));
  HexLow.Interfaces.RealOutput az_ref(unit="m/s2") "Reference vertical acceleration"
    annotation(Placement(transformation(origin={106.5,-81.8}, extent={{-6.5,-6.5},{6.5,6.5}})));

  Real s[7](each unit="1") "Normalised time within each segment";
  Real h[7](each unit="1") "Quintic blend of each segment, 0 before it and 1 after it";
  Real hd[7](each unit="1/s") "Time derivative of h";
  Real hdd[7](each unit="1/s2") "Second time derivative of h";
equation
  for i in 1:7 loop
    assert(tw[i + 1] > tw[i], "HexLow.Sources.Reference: waypoint times must increase strictly");
    s[i] = (time - tw[i])/(tw[i + 1] - tw[i]);
    h[i] = HexLow.Functions.smoothStep(s[i]);
    hd[i] = HexLow.Functions.smoothStepDer(s[i])/(tw[i + 1] - tw[i]);
    hdd[i] = HexLow.Functions.smoothStepDer2(s[i])/(tw[i + 1] - tw[i])^2;
  end for;
  x_ref = xw[1]
    + (xw[2] - xw[1])*h[1]
    + (xw[3] - xw[2])*h[2]
    + (xw[4] - xw[3])*h[3]
    + (xw[5] - xw[4])*h[4]
    + (xw[6] - xw[5])*h[5]
    + (xw[7] - xw[6])*h[6]
    + (xw[8] - xw[7])*h[7];
  y_ref = yw[1]
    + (yw[2] - yw[1])*h[1]
    + (yw[3] - yw[2])*h[2]
    + (yw[4] - yw[3])*h[3]
    + (yw[5] - yw[4])*h[4]
    + (yw[6] - yw[5])*h[5]
    + (yw[7] - yw[6])*h[6]
    + (yw[8] - yw[7])*h[7];
  z_ref = zw[1]
    + (zw[2] - zw[1])*h[1]
    + (zw[3] - zw[2])*h[2]
    + (zw[4] - zw[3])*h[3]
    + (zw[5] - zw[4])*h[4]
    + (zw[6] - zw[5])*h[5]
    + (zw[7] - zw[6])*h[6]
    + (zw[8] - zw[7])*h[7];
  psi_ref = psiw[1]
    + (psiw[2] - psiw[1])*h[1]
    + (psiw[3] - psiw[2])*h[2]
    + (psiw[4] - psiw[3])*h[3]
    + (psiw[5] - psiw[4])*h[4]
    + (psiw[6] - psiw[5])*h[5]
    + (psiw[7] - psiw[6])*h[6]
    + (psiw[8] - psiw[7])*h[7];
  vx_ref = (xw[2] - xw[1])*hd[1]
    + (xw[3] - xw[2])*hd[2]
    + (xw[4] - xw[3])*hd[3]
    + (xw[5] - xw[4])*hd[4]
    + (xw[6] - xw[5])*hd[5]
    + (xw[7] - xw[6])*hd[6]
    + (xw[8] - xw[7])*hd[7];
  vy_ref = (yw[2] - yw[1])*hd[1]
    + (yw[3] - yw[2])*hd[2]
    + (yw[4] - yw[3])*hd[3]
    + (yw[5] - yw[4])*hd[4]
    + (yw[6] - yw[5])*hd[5]
    + (yw[7] - yw[6])*hd[6]
    + (yw[8] - yw[7])*hd[7];
  vz_ref = (zw[2] - zw[1])*hd[1]
    + (zw[3] - zw[2])*hd[2]
    + (zw[4] - zw[3])*hd[3]
    + (zw[5] - zw[4])*hd[4]
    + (zw[6] - zw[5])*hd[5]
    + (zw[7] - zw[6])*hd[6]
    + (zw[8] - zw[7])*hd[7];
  psi_dot_ref = (psiw[2] - psiw[1])*hd[1]
    + (psiw[3] - psiw[2])*hd[2]
    + (psiw[4] - psiw[3])*hd[3]
    + (psiw[5] - psiw[4])*hd[4]
    + (psiw[6] - psiw[5])*hd[5]
    + (psiw[7] - psiw[6])*hd[6]
    + (psiw[8] - psiw[7])*hd[7];
  ax_ref = (xw[2] - xw[1])*hdd[1]
    + (xw[3] - xw[2])*hdd[2]
    + (xw[4] - xw[3])*hdd[3]
    + (xw[5] - xw[4])*hdd[4]
    + (xw[6] - xw[5])*hdd[5]
    + (xw[7] - xw[6])*hdd[6]
    + (xw[8] - xw[7])*hdd[7];
  ay_ref = (yw[2] - yw[1])*hdd[1]
    + (yw[3] - yw[2])*hdd[2]
    + (yw[4] - yw[3])*hdd[3]
    + (yw[5] - yw[4])*hdd[4]
    + (yw[6] - yw[5])*hdd[5]
    + (yw[7] - yw[6])*hdd[6]
    + (yw[8] - yw[7])*hdd[7];
  az_ref = (zw[2] - zw[1])*hdd[1]
    + (zw[3] - zw[2])*hdd[2]
    + (zw[4] - zw[3])*hdd[3]
    + (zw[5] - zw[4])*hdd[4]
    + (zw[6] - zw[5])*hdd[5]
    + (zw[7] - zw[6])*hdd[6]
    + (zw[8] - zw[7])*hdd[7];
  annotation(Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Rectangle(extent={{-100,100},{100,-100}}, lineColor={0,0,127}, fillColor={255,255,255},
        fillPattern=FillPattern.Solid),
      Text(extent={{-150,150},{150,122}}, textString="%name", textColor={0,0,255}),
      Text(extent={{-90,90},{90,50}}, textString="DT", textColor={0,0,127}),
      Line(points={{-80,-70},{-40,-70},{0,20},{40,20},{80,-40}}, color={0,0,127}, smooth=Smooth.Bezier)}),
    Documentation(info="<html>
<p>Between consecutive waypoints i and i+1 every coordinate moves with the quintic blend
h(s) = 10 s^3 - 15 s^4 + 6 s^5, s = (t - t_i)/(t_(i+1) - t_i): position, velocity and acceleration
are continuous, and the trajectory comes to rest at every waypoint. The output is the first
waypoint plus the sum of all blended increments, so no segment search is needed. Before t1
the reference stays at waypoint 1, after t8 at waypoint 8. Unused waypoints repeat the last
position at later times (the defaults: take off to 5 m in 6 s and hover).</p>
<p>The waypoint data are scalar parameters (t1..t8, x1..x8, ...) so that every one is a
separate FMU parameter.</p>
</html>"));
end Reference;
