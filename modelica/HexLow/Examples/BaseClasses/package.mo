within HexLow.Examples;
package BaseClasses "Wiring shared by the examples"
  annotation(Documentation(info="<html><p>The closed loop without a scenario.</p></html>"));
end BaseClasses;
