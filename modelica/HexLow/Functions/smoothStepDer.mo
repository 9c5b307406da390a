within HexLow.Functions;
function smoothStepDer "First derivative of smoothStep with respect to s (zero outside [0, 1])"
  input Real s "Normalised time";
  output Real y "30 c^2 (1 - c)^2 with c = s clamped to [0, 1]";
protected
  Real c "s clamped to [0, 1]";
algorithm
  c := min(max(s, 0), 1);
  y := 30*c*c*(1 - c)*(1 - c);
  annotation(Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Text(extent={{-150,105},{150,145}}, textString="%name", textColor={0,0,255}),
      Ellipse(extent={{-100,-100},{100,100}}, lineColor={108,88,49}, fillColor={255,215,136},
        fillPattern=FillPattern.Solid),
      Text(extent={{-90,-90},{90,90}}, textString="f", textColor={108,88,49})}));
end smoothStepDer;
