within HexLow.Controllers;
package Internal "Building blocks of the controllers"
  annotation(Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Rectangle(extent={{-100,-100},{100,100}}, lineColor={200,200,200}, fillColor={248,248,248},
        fillPattern=FillPattern.HorizontalCylinder, radius=25),
      Rectangle(extent={{-100,-100},{100,100}}, lineColor={128,128,128}, radius=25)}),
    Documentation(info="<html><p>Not meant to be used on their own.</p></html>"));
end Internal;
