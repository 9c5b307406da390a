within HexLow;
package Parameters "Parameter records"
  annotation(Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Rectangle(extent={{-100,-100},{100,100}}, lineColor={200,200,200}, fillColor={248,248,248},
        fillPattern=FillPattern.HorizontalCylinder, radius=25),
      Rectangle(extent={{-100,-100},{100,100}}, lineColor={128,128,128}, radius=25),
      Text(extent={{-80,-60},{80,60}}, textString="p", textColor={0,0,127})}),
    Documentation(info="<html><p>Records of vehicle data.</p></html>"));
end Parameters;
