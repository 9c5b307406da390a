within HexLow;
package Interfaces "Connectors, and partial blocks that fix the signal names of interchangeable components"
  annotation(Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Rectangle(extent={{-100,-100},{100,100}}, lineColor={200,200,200}, fillColor={248,248,248},
        fillPattern=FillPattern.HorizontalCylinder, radius=25),
      Rectangle(extent={{-100,-100},{100,100}}, lineColor={128,128,128}, radius=25),
      Polygon(points={{-60,40},{0,0},{-60,-40},{-60,40}}, lineColor={0,0,127}, fillColor={0,0,127}, fillPattern=FillPattern.Solid),
      Polygon(points={{10,40},{70,0},{10,-40},{10,40}}, lineColor={0,0,127}, fillColor={255,255,255}, fillPattern=FillPattern.Solid)}),
    Documentation(info="<html><p>The causal connectors <code>RealInput</code>,
<code>RealOutput</code> and <code>BooleanOutput</code> (as the Modelica Standard Library's, so that
HexLow stands alone) and the partial controller. An FMU built from a block extending
<code>PartialController</code> has exactly the inputs and outputs listed there, named as the
connectors.</p></html>"));
end Interfaces;
