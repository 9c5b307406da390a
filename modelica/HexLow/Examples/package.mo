within HexLow;
package Examples "Monolithic closed loops of the paper's cases"
  annotation(Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Rectangle(extent={{-100,-100},{100,100}}, lineColor={200,200,200}, fillColor={248,248,248},
        fillPattern=FillPattern.HorizontalCylinder, radius=25),
      Rectangle(extent={{-100,-100},{100,100}}, lineColor={128,128,128}, radius=25),
      Polygon(points={{-36,60},{64,0},{-36,-60},{-36,60}}, lineColor={0,0,255}, fillColor={75,138,73},
        pattern=LinePattern.None, fillPattern=FillPattern.Solid)}),
    Documentation(info="<html><p>Each example is the whole loop of Fig. 2 (reference,
disturbance, planner, controller, plant) in one model, with the scenario set by parameter
values; the same values applied to the component FMUs give the co-simulation.</p></html>"));
end Examples;
