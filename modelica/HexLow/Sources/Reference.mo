within HexLow.Sources;
block Reference "Trajectory through 8 waypoints (time, x, y, z, psi), quintic and at rest at every waypoint"
  parameter Real t[8](each unit="s") = {0, 6, 1000, 1001, 1002, 1003, 1004, 1005}
    "Times of the waypoints (strictly increasing)" annotation(Dialog(group="Waypoints"));
  parameter Real x[8](each unit="m") = {0, 0, 0, 0, 0, 0, 0, 0} "x positions at the waypoints"
    annotation(Dialog(group="Waypoints"));
  parameter Real y[8](each unit="m") = {0, 0, 0, 0, 0, 0, 0, 0} "y positions at the waypoints"
    annotation(Dialog(group="Waypoints"));
  parameter Real z[8](each unit="m") = {0, 5, 5, 5, 5, 5, 5, 5} "Altitudes at the waypoints"
    annotation(Dialog(group="Waypoints"));
  parameter Real psi[8](each unit="rad", each displayUnit="deg") = {0, 0, 0, 0, 0, 0, 0, 0}
    "Yaw angles at the waypoints" annotation(Dialog(group="Waypoints"));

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
    assert(t[i + 1] > t[i], "HexLow.Sources.Reference: waypoint times must increase strictly");
    s[i] = (time - t[i])/(t[i + 1] - t[i]);
    h[i] = HexLow.Functions.smoothStep(s[i]);
    hd[i] = HexLow.Functions.smoothStepDer(s[i])/(t[i + 1] - t[i]);
    hdd[i] = HexLow.Functions.smoothStepDer2(s[i])/(t[i + 1] - t[i])^2;
  end for;
  // the first waypoint plus every segment's increment times its blend (and its derivatives)
  x_ref = x[1] + sum((x[2:end] - x[1:end - 1]) .* h);
  y_ref = y[1] + sum((y[2:end] - y[1:end - 1]) .* h);
  z_ref = z[1] + sum((z[2:end] - z[1:end - 1]) .* h);
  psi_ref = psi[1] + sum((psi[2:end] - psi[1:end - 1]) .* h);
  vx_ref = sum((x[2:end] - x[1:end - 1]) .* hd);
  vy_ref = sum((y[2:end] - y[1:end - 1]) .* hd);
  vz_ref = sum((z[2:end] - z[1:end - 1]) .* hd);
  psi_dot_ref = sum((psi[2:end] - psi[1:end - 1]) .* hd);
  ax_ref = sum((x[2:end] - x[1:end - 1]) .* hdd);
  ay_ref = sum((y[2:end] - y[1:end - 1]) .* hdd);
  az_ref = sum((z[2:end] - z[1:end - 1]) .* hdd);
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
waypoint plus the sum of all blended increments, so no segment search is needed. Before t[1]
the reference stays at waypoint 1, after t[8] at waypoint 8. Unused waypoints repeat the last
position at later times (the defaults: take off to 5 m in 6 s and hover).</p>
<p>The waypoints are five vectors of eight, <code>t</code>, <code>x</code>, <code>y</code>,
<code>z</code>, <code>psi</code> (a modifier gives a whole vector, <code>ref(t={0, 5, ...})</code>);
in the FMU each element is a parameter of its own, <code>t[1]</code> ... <code>t[8]</code>.</p>
</html>"));
end Reference;
