within ExporterTests.Functions;
function limit "Clamp u to [uMin, uMax]"
  input Real u "Value";
  input Real uMin "Lower limit";
  input Real uMax "Upper limit";
  output Real y "Clamped value";
algorithm
  if u > uMax then
    y := uMax;
  elseif u < uMin then
    y := uMin;
  else
    y := u;
  end if;
end limit;
