within HexLow.Examples;
package BaseClasses "Wiring shared by the examples"
  annotation(Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Rectangle(extent={{-100,-100},{100,100}}, lineColor={200,200,200}, fillColor={248,248,248},
        fillPattern=FillPattern.HorizontalCylinder, radius=25),
      Rectangle(extent={{-100,-100},{100,100}}, lineColor={128,128,128}, radius=25)}),
    Documentation(info="<html><p>The closed loop without a scenario.</p></html>"));
end BaseClasses;
