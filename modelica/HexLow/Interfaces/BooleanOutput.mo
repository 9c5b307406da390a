within HexLow.Interfaces;
connector BooleanOutput = output Boolean "'output Boolean' as connector"
  annotation(defaultComponentName="y",
    Icon(coordinateSystem(preserveAspectRatio=true, extent={{-100,-100},{100,100}}, initialScale=0.2),
      graphics={Polygon(points={{-100,100},{100,0},{-100,-100},{-100,100}}, lineColor={255,0,255},
        fillColor={255,255,255}, fillPattern=FillPattern.Solid)}),
    Diagram(coordinateSystem(preserveAspectRatio=true, extent={{-100,-100},{100,100}}, initialScale=0.2),
      graphics={Polygon(points={{-100,50},{0,0},{-100,-50},{-100,50}}, lineColor={255,0,255}, fillColor={255,255,255},
        fillPattern=FillPattern.Solid),
      Text(extent={{30,110},{30,60}}, textString="%name", textColor={255,0,255})}),
    Documentation(info="<html><p>One Boolean signal, output of a causal block, as the Modelica Standard
Library's <code>Modelica.Blocks.Interfaces.BooleanOutput</code> (same icon, same colours), declared here so that
HexLow needs no other library. A declaration <code>BooleanOutput x(unit=\"m\") \"...\"</code> is the
variable <code>x</code> with causality output: the FMU of a block has the same variable names as with
<code>output Boolean x</code>.</p></html>"));
