within HexLow;
package Planner "Outer position loop, attitude calculation (ACM) and close-to-ground planners (ATCGP, ALCGP)"
  annotation(Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Rectangle(extent={{-100,-100},{100,100}}, lineColor={200,200,200}, fillColor={248,248,248},
        fillPattern=FillPattern.HorizontalCylinder, radius=25),
      Rectangle(extent={{-100,-100},{100,100}}, lineColor={128,128,128}, radius=25),
      Text(extent={{-80,-60},{80,60}}, textString="CG", textColor={0,0,127})}),
    Documentation(info="<html><p>One block, <code>CGPlanner</code>, exported as one FMU.</p></html>"));
end Planner;
