within HexLow;
package Sources "Reference trajectory and disturbance signals"
  annotation(Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Rectangle(extent={{-100,-100},{100,100}}, lineColor={200,200,200}, fillColor={248,248,248},
        fillPattern=FillPattern.HorizontalCylinder, radius=25),
      Rectangle(extent={{-100,-100},{100,100}}, lineColor={128,128,128}, radius=25)}),
    Documentation(info="<html><p>Signal sources with parameters only, so that a scenario
is a set of FMUs plus parameter values.</p></html>"));
end Sources;
