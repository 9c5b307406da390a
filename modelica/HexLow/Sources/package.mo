within HexLow;
package Sources "Reference trajectory and disturbance signals"
  annotation(Documentation(info="<html><p>Signal sources with parameters only, so that a scenario
is a set of FMUs plus parameter values.</p></html>"));
end Sources;
