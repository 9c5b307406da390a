within HexLow;
package Controllers "Interchangeable altitude/attitude controllers (all extend Interfaces.PartialController)"
  annotation(Documentation(info="<html><p><code>SMC</code> (the paper's PL-SMC and AL-SMC),
<code>PID</code> and <code>FLC</code> (fuzzy), with identical inputs and outputs.
<code>Internal</code> holds their building blocks.</p></html>"));
end Controllers;
