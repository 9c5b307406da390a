within HexLow.Functions;
function normalNoise "Deterministic standard normal sample of the stream (seed, channel) held over each interval"
  import HexLow.Constants.pi;
  input Real t(unit="s") "Time";
  input Real interval(unit="s", min=0) "Sample interval (> 0): sample number k = round(t/interval)";
  input Real seed "Seed of the stream (an integer value)";
  input Real channel "Channel of the stream (an integer value), so that channels are independent";
  output Real y(unit="1") "Standard normal value, the same for the same (k, seed, channel)";
protected
  Real k "Sample number";
  Real s[2] "Scaled sines of (k, seed, channel)";
  Real u[2] "Uniform values in (0, 1), the fractional parts of s";
algorithm
  k := noEvent(floor(t/interval + 0.5));
  s[1] := 43758.5453*sin(12.9898*k + 78.233*seed + 37.719*channel);
  s[2] := 24634.6345*sin(39.3468*k + 11.135*seed + 83.155*channel);
  for j in 1:2 loop
    u[j] := 1e-12 + (1 - 2e-12)*(s[j] - noEvent(floor(s[j])));
  end for;
  y := sqrt(-2*log(u[1]))*cos(2*pi*u[2]);
  annotation(Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Text(extent={{-150,105},{150,145}}, textString="%name", textColor={0,0,255}),
      Ellipse(extent={{-100,-100},{100,100}}, lineColor={108,88,49}, fillColor={255,215,136},
        fillPattern=FillPattern.Solid),
      Text(extent={{-90,-90},{90,90}}, textString="f", textColor={108,88,49})}),
    Documentation(info="<html><p>Box-Muller transform of two uniform values in (0, 1),
each the fractional part of a scaled sine of (k, seed, channel): a hash, not a recursive
generator, so a sample depends on its number only; a run is deterministic whatever the solver's
steps, and reproducible from the seed. The statistics are those of a noise source, not of a
cryptographic generator (mean and standard deviation checked in tests/test_vehicle.py). A loop,
so it is compiled to a C function: its <code>floor</code> is a fractional part, not an event.</p></html>"));
end normalNoise;
