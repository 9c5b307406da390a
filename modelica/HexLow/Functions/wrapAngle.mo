within HexLow.Functions;
function wrapAngle "Wrap an angle to (-pi, pi]"
  input Real a(unit="rad", displayUnit="deg") "Angle";
  output Real y(unit="rad", displayUnit="deg") "The same direction in (-pi, pi]";
algorithm
  y := atan2(sin(a), cos(a));
  annotation(Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Text(extent={{-150,105},{150,145}}, textString="%name", textColor={0,0,255}),
      Ellipse(extent={{-100,-100},{100,100}}, lineColor={108,88,49}, fillColor={255,215,136},
        fillPattern=FillPattern.Solid),
      Text(extent={{-90,-90},{90,90}}, textString="f", textColor={108,88,49})}));
end wrapAngle;
