within HexLow;
package Interfaces "Partial blocks that fix the signal names of interchangeable components"
  annotation(Documentation(info="<html><p>Connector-free causal interfaces: an FMU built from a
block extending one of these has exactly the inputs and outputs listed here.</p></html>"));
end Interfaces;
