within HexLow.Functions;
function clamp "Limit u to [lower, upper]"
  input Real u "Input";
  input Real lower "Lower limit";
  input Real upper "Upper limit (>= lower)";
  output Real y "u limited to [lower, upper]";
algorithm
  y := min(max(u, lower), upper);
  annotation(Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Text(extent={{-150,105},{150,145}}, textString="%name", textColor={0,0,255}),
      Ellipse(extent={{-100,-100},{100,100}}, lineColor={108,88,49}, fillColor={255,215,136},
        fillPattern=FillPattern.Solid),
      Text(extent={{-90,-90},{90,90}}, textString="f", textColor={108,88,49})}),
    Documentation(info="<html><p>min/max rather than if-statements, so that it inlines
without event-generating relations.</p></html>"));
end clamp;
