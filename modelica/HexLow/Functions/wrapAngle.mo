within HexLow.Functions;
function wrapAngle "Wrap an angle to (-pi, pi]"
  input Real a(unit="rad", displayUnit="deg") "Angle";
  output Real y(unit="rad", displayUnit="deg") "The same direction in (-pi, pi]";
algorithm
  y := atan2(sin(a), cos(a));
end wrapAngle;
