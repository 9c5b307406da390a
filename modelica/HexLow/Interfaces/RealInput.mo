within HexLow.Interfaces;
connector RealInput = input Real "'input Real' as connector"
  annotation(defaultComponentName="u",
    Icon(coordinateSystem(preserveAspectRatio=true, extent={{-100,-100},{100,100}}, initialScale=0.2),
      graphics={Polygon(points={{-100,100},{100,0},{-100,-100},{-100,100}}, lineColor={0,0,127},
        fillColor={0,0,127}, fillPattern=FillPattern.Solid)}),
    Diagram(coordinateSystem(preserveAspectRatio=true, extent={{-100,-100},{100,100}}, initialScale=0.2),
      graphics={Polygon(points={{0,50},{100,0},{0,-50},{0,50}}, lineColor={0,0,127}, fillColor={0,0,127},
        fillPattern=FillPattern.Solid),
      Text(extent={{-10,85},{-10,60}}, textString="%name", textColor={0,0,127})}),
    Documentation(info="<html><p>One Real signal, input of a causal block, as the Modelica Standard
Library's <code>Modelica.Blocks.Interfaces.RealInput</code> (same icon, same colours), declared here so that
HexLow needs no other library. A declaration <code>RealInput x(unit=\"m\") \"...\"</code> is the
variable <code>x</code> with causality input: the FMU of a block has the same variable names as with
<code>input Real x</code>.</p></html>"));
