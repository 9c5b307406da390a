within HexLow;
package Parameters "Parameter records"
  annotation(Documentation(info="<html><p>Records of vehicle data.</p></html>"));
end Parameters;
