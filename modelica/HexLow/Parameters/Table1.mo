within HexLow.Parameters;
record Table1 "Hexacopter parameters of Table 1"
  parameter Real m(unit="kg", min=0) = 5.2 "Mass of the platform";
  parameter Real l(unit="m", min=0) = 0.48 "Length of each arm";
  parameter Real Ix(unit="kg.m2", min=0) = 5.6e-3 "Moment of inertia around the body x-axis";
  parameter Real Iy(unit="kg.m2", min=0) = 5.6e-3 "Moment of inertia around the body y-axis";
  parameter Real Iz(unit="kg.m2", min=0) = 9.1e-3 "Moment of inertia around the body z-axis";
  parameter Real kT(unit="N.s2/rad2", min=0) = 1.126e-4
    "Rotor thrust coefficient k_T of eq (1), F = k_T*omega^2 (Table 1 value labelled C_Q)";
  parameter Real kQ(unit="N.m.s2/rad2", min=0) = 2.365e-5
    "Rotor drag-torque coefficient k_Q of eq (1), M = k_Q*omega^2 (Table 1 value labelled C_T)";
  parameter Real r(unit="m", min=0) = 0.21 "Propeller radius";
  parameter Real rho(unit="kg/m3", min=0) = 1.2 "Air density";
  parameter Real g(unit="m/s2", min=0) = 9.81 "Acceleration of gravity";
  parameter Real z_cg(unit="m", min=0) = 2 "Near-ground threshold distance";
  final parameter Real cT(unit="1") = kT/(rho*r^4*3.14159265358979)
    "Dimensionless thrust coefficient c_T = k_T/(rho*r^4*pi) implied by k_T (derived)";
  final parameter Real cQ(unit="1") = kQ/(rho*r^5*3.14159265358979)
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
</html>"));
end Table1;
