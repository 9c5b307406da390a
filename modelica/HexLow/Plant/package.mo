within HexLow;
package Plant "Hexacopter rigid-body model with rotors, allocation and ground contact"
  annotation(Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Rectangle(extent={{-100,-100},{100,100}}, lineColor={200,200,200}, fillColor={248,248,248},
        fillPattern=FillPattern.HorizontalCylinder, radius=25),
      Rectangle(extent={{-100,-100},{100,100}}, lineColor={128,128,128}, radius=25),
      Text(extent={{-80,-60},{80,60}}, textString="UAV", textColor={0,0,127})}),
    Documentation(info="<html><p>The vehicle: <code>Hexacopter</code> (inputs U and
disturbances, outputs the measured state) and its <code>Allocation</code>.</p></html>"));
end Plant;
