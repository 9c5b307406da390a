within HexLow.Functions;
function sat "Boundary-layer saturation of eq (19): -1, sigma/delta or 1"
  input Real sigma "Sliding variable";
  input Real delta(min=0) "Boundary-layer width (> 0)";
  output Real y(unit="1") "sat(sigma) in [-1, 1]";
algorithm
  y := min(max(sigma/delta, -1), 1);
  annotation(Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Text(extent={{-150,105},{150,145}}, textString="%name", textColor={0,0,255}),
      Ellipse(extent={{-100,-100},{100,100}}, lineColor={108,88,49}, fillColor={255,215,136},
        fillPattern=FillPattern.Solid),
      Text(extent={{-90,-90},{90,90}}, textString="f", textColor={108,88,49})}),
    Documentation(info="<html><p>sat(sigma) = -1 for sigma &le; -delta, sigma/delta
inside the boundary layer and 1 for sigma &ge; delta (eq 19). A wider delta gives less chattering
and a larger steady error (the paper's sentence on the trade-off has the two reversed). The caller asserts delta &gt; 0
(a function here may only assign and branch). Written with min/max: an if-statement inlines as a
relation that the front end turns into an event.</p></html>"));
end sat;
