within HexLow;
package Functions "Scalar helper functions (algorithm sections of assignments and if-statements only)"
  annotation(Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Rectangle(extent={{-100,-100},{100,100}}, lineColor={200,200,200}, fillColor={248,248,248},
        fillPattern=FillPattern.HorizontalCylinder, radius=25),
      Rectangle(extent={{-100,-100},{100,100}}, lineColor={128,128,128}, radius=25),
      Text(extent={{-80,-60},{80,60}}, textString="f", textColor={0,0,127})}),
    Documentation(info="<html><p>Pure functions used by the blocks. They contain no
for-loops so that the front end can inline them.</p></html>"));
end Functions;
