within HexLow.Functions;
function triangle "Triangular membership function with centre c and half-width w"
  input Real x "Input (normalised)";
  input Real c "Centre, where the membership is 1";
  input Real w(min=0) "Half-width, where the membership reaches 0 (> 0)";
  output Real mu(unit="1") "Degree of membership in [0, 1]";
algorithm
  mu := max(1 - abs(x - c)/w, 0);
  annotation(Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Text(extent={{-150,105},{150,145}}, textString="%name", textColor={0,0,255}),
      Ellipse(extent={{-100,-100},{100,100}}, lineColor={108,88,49}, fillColor={255,215,136},
        fillPattern=FillPattern.Solid),
      Text(extent={{-90,-90},{90,90}}, textString="f", textColor={108,88,49})}));
end triangle;
