within HexLow;
package Interfaces "Connectors, and partial blocks that fix the signal names of interchangeable components"
  annotation(Documentation(info="<html><p>The causal connectors <code>RealInput</code>,
<code>RealOutput</code> and <code>BooleanOutput</code> (as the Modelica Standard Library's, so that
HexLow stands alone) and the partial controller. An FMU built from a block extending
<code>PartialController</code> has exactly the inputs and outputs listed there, named as the
connectors.</p></html>"));
end Interfaces;
