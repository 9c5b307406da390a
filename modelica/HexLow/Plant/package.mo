within HexLow;
package Plant "Hexacopter rigid-body model with rotors, allocation and ground contact"
  annotation(Documentation(info="<html><p>The vehicle: <code>Hexacopter</code> (inputs U and
disturbances, outputs the measured state) and its <code>Allocation</code>.</p></html>"));
end Plant;
