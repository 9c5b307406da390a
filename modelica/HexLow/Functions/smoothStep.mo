within HexLow.Functions;
function smoothStep "Quintic step from 0 to 1 over s in [0, 1] with zero slope and curvature at both ends"
  input Real s "Normalised time (clamped to [0, 1])";
  output Real y "10 c^3 - 15 c^4 + 6 c^5 with c = s clamped to [0, 1]";
protected
  Real c "s clamped to [0, 1]";
algorithm
  c := min(max(s, 0), 1);
  y := c*c*c*(10 + c*(-15 + 6*c));
  annotation(Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Text(extent={{-150,105},{150,145}}, textString="%name", textColor={0,0,255}),
      Ellipse(extent={{-100,-100},{100,100}}, lineColor={108,88,49}, fillColor={255,215,136},
        fillPattern=FillPattern.Solid),
      Text(extent={{-90,-90},{90,90}}, textString="f", textColor={108,88,49})}),
    Documentation(info="<html><p>Written with min/max rather than if-statements so
that it inlines without event-generating relations.</p></html>"));
end smoothStep;
