within HexLow;
package Constants "Mathematical constants, declared as Modelica.Constants declares them (HexLow needs no other library)"
  final constant Real pi = 3.14159265358979323846 "Ratio of a circle's circumference to its diameter";
  final constant Real D2R(unit="rad/deg") = pi/180 "Degree to radian";
  final constant Real R2D(unit="deg/rad") = 180/pi "Radian to degree";
  annotation(Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Rectangle(extent={{-100,-100},{100,100}}, lineColor={200,200,200}, fillColor={248,248,248},
        fillPattern=FillPattern.HorizontalCylinder, radius=25),
      Rectangle(extent={{-100,-100},{100,100}}, lineColor={128,128,128}, radius=25),
      Text(extent={{-80,-60},{80,60}}, textString="pi", textColor={0,0,127})}),
    Documentation(info="<html><p>What the blocks use of <code>Modelica.Constants</code>: <code>pi</code>
(as a literal; the MSL writes 2*asin(1), which needs <code>Modelica.Math</code>), <code>D2R</code> and
<code>R2D</code>.
A parameter bound to an expression of them and of literals, <code>w = 0.02*pi</code>, is still a
parameter an FMU's importer can set, with the value as its start (docs/exporter.md).</p></html>"));
end Constants;
