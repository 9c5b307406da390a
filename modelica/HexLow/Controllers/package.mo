within HexLow;
package Controllers "Interchangeable altitude/attitude controllers (all extend Interfaces.PartialController)"
  annotation(Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Rectangle(extent={{-100,-100},{100,100}}, lineColor={200,200,200}, fillColor={248,248,248},
        fillPattern=FillPattern.HorizontalCylinder, radius=25),
      Rectangle(extent={{-100,-100},{100,100}}, lineColor={128,128,128}, radius=25),
      Text(extent={{-80,-60},{80,60}}, textString="U", textColor={0,0,127})}),
    Documentation(info="<html><p><code>SMC</code> (the paper's PL-SMC and AL-SMC),
<code>PID</code> and <code>FLC</code> (fuzzy), with identical inputs and outputs.
<code>Internal</code> holds their building blocks.</p></html>"));
end Controllers;
