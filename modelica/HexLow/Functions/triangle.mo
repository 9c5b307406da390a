within HexLow.Functions;
function triangle "Triangular membership function with centre c and half-width w"
  input Real x "Input (normalised)";
  input Real c "Centre, where the membership is 1";
  input Real w(min=0) "Half-width, where the membership reaches 0 (> 0)";
  output Real mu(unit="1") "Degree of membership in [0, 1]";
algorithm
  mu := max(1 - abs(x - c)/w, 0);
end triangle;
