within HexLow.Controllers.Internal;
block FuzzyPD "Sugeno fuzzy PD: 7 triangular sets on the normalised error and error rate, 49 rules, singleton consequents, weighted-average defuzzification"
  parameter Real eN(min=1e-9) = 1 "Error that maps to the edge of the universe [-1, 1] (in the unit of e)"
    annotation(Dialog(group="Scaling"));
  parameter Real deN(min=1e-9) = 1 "Error rate that maps to the edge of the universe [-1, 1] (in the unit of de)"
    annotation(Dialog(group="Scaling"));
  parameter Real uN = 1 "Output for the normalised consequent 1 (in the unit of u)" annotation(Dialog(group="Scaling"));
  parameter Real sNB(unit="1") = -1 "Singleton consequent of the output set NB" annotation(Dialog(group="Consequents"));
  parameter Real sNM(unit="1") = -0.6 "Singleton consequent of the output set NM" annotation(Dialog(group="Consequents"));
  parameter Real sNS(unit="1") = -0.25 "Singleton consequent of the output set NS" annotation(Dialog(group="Consequents"));
  parameter Real sZE(unit="1") = 0 "Singleton consequent of the output set ZE" annotation(Dialog(group="Consequents"));
  parameter Real sPS(unit="1") = 0.25 "Singleton consequent of the output set PS" annotation(Dialog(group="Consequents"));
  parameter Real sPM(unit="1") = 0.6 "Singleton consequent of the output set PM" annotation(Dialog(group="Consequents"));
  parameter Real sPB(unit="1") = 1 "Singleton consequent of the output set PB" annotation(Dialog(group="Consequents"));
  final parameter Real R[7,7](each unit="1") = {{sNB, sNB, sNB, sNB, sNM, sNS, sZE},
      {sNB, sNB, sNB, sNM, sNS, sZE, sPS},
      {sNB, sNB, sNM, sNS, sZE, sPS, sPM},
      {sNB, sNM, sNS, sZE, sPS, sPM, sPB},
      {sNM, sNS, sZE, sPS, sPM, sPB, sPB},
      {sNS, sZE, sPS, sPM, sPB, sPB, sPB},
      {sZE, sPS, sPM, sPB, sPB, sPB, sPB}}
    "Rule table: consequent of rule (E = set i, DE = set j), sets NB NM NS ZE PS PM PB";
  parameter Real c[7](each unit="1") = {-1, -2/3, -1/3, 0, 1/3, 2/3, 1} "Centres of the seven input sets";
  parameter Real w(unit="1") = 1/3 "Half-width of every triangular input set";

  HexLow.Interfaces.RealInput e "Error (desired - actual)"
    annotation(Placement(transformation(origin={-110,45}, extent={{-10,-10},{10,10}})));
  HexLow.Interfaces.RealInput de "Error rate"
    annotation(Placement(transformation(origin={-110,-45}, extent={{-10,-10},{10,10}})));
  HexLow.Interfaces.RealOutput u "Defuzzified output, uN times a value in [-1, 1]"
    annotation(Placement(transformation(origin={110,0}, extent={{-10,-10},{10,10}})));

  Real E(unit="1") "Normalised error, clamped to [-1, 1]";
  Real DE(unit="1") "Normalised error rate, clamped to [-1, 1]";
  Real muE[7](each unit="1") "Membership of E in NB ... PB";
  Real muDE[7](each unit="1") "Membership of DE in NB ... PB";
  Real row[7](each unit="1") "Rule consequents for each E set, weighted by the DE memberships";
  Real activation(unit="1") "Total rule activation (sum of all min/product firing strengths)";
equation
  assert(eN > 0 and deN > 0, "HexLow.Controllers.Internal.FuzzyPD: eN and deN must be > 0");
  E = HexLow.Functions.clamp(e/eN, -1, 1);
  DE = HexLow.Functions.clamp(de/deN, -1, 1);
  for k in 1:7 loop
    muE[k] = HexLow.Functions.triangle(E, c[k], w);
    muDE[k] = HexLow.Functions.triangle(DE, c[k], w);
  end for;
  row = R*muDE;
  activation = sum(muE)*sum(muDE);
  u = uN*(muE*row)/max(activation, 1e-12);
  annotation(Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Rectangle(extent={{-100,100},{100,-100}}, lineColor={0,0,127}, fillColor={255,255,255},
        fillPattern=FillPattern.Solid),
      Text(extent={{-150,150},{150,122}}, textString="%name", textColor={0,0,255}),
      Text(extent={{-90,80},{90,40}}, textString="fuzzy PD", textColor={0,0,127}),
      Line(points={{-80,-60},{-50,0},{-20,-60},{10,0},{40,-60},{70,0}}, color={0,0,127})}),
    Documentation(info="<html>
<p><b>Fuzzification.</b> E = e/eN and DE = de/deN are clamped to the universe [-1, 1] and
fuzzified by seven triangular sets NB, NM, NS, ZE, PS, PM, PB with centres -1, -2/3, ..., 1 and
half-width 1/3 (a strong partition: memberships sum to 1; the outer sets act as shoulders
because of the clamping).</p>
<p><b>Rule base</b> (49 rules, &quot;if E is A_i and DE is B_j then u is C_ij&quot;; rows E, columns DE):</p>
<table border=\"1\"><tr><th>E \\ DE</th><th>NB</th><th>NM</th><th>NS</th><th>ZE</th><th>PS</th><th>PM</th><th>PB</th></tr>
<tr><td>NB</td><td>NB</td><td>NB</td><td>NB</td><td>NB</td><td>NM</td><td>NS</td><td>ZE</td></tr>
<tr><td>NM</td><td>NB</td><td>NB</td><td>NB</td><td>NM</td><td>NS</td><td>ZE</td><td>PS</td></tr>
<tr><td>NS</td><td>NB</td><td>NB</td><td>NM</td><td>NS</td><td>ZE</td><td>PS</td><td>PM</td></tr>
<tr><td>ZE</td><td>NB</td><td>NM</td><td>NS</td><td>ZE</td><td>PS</td><td>PM</td><td>PB</td></tr>
<tr><td>PS</td><td>NM</td><td>NS</td><td>ZE</td><td>PS</td><td>PM</td><td>PB</td><td>PB</td></tr>
<tr><td>PM</td><td>NS</td><td>ZE</td><td>PS</td><td>PM</td><td>PB</td><td>PB</td><td>PB</td></tr>
<tr><td>PB</td><td>ZE</td><td>PS</td><td>PM</td><td>PB</td><td>PB</td><td>PB</td><td>PB</td></tr>
</table>
<p><b>Inference and defuzzification.</b> Product t-norm for &quot;and&quot;, singleton consequents
C = (NB -1, NM -0.6, NS -0.25, ZE 0, PS 0.25, PM 0.6, PB 1), weighted average
u = uN*sum(mu_i(E) mu_j(DE) C_ij)/sum(mu_i(E) mu_j(DE)) (zero-order Sugeno). The consequents
are spaced more closely near ZE, so the controller is gentler near zero error (slope 0.75 per
unit of E + DE) and steeper far from it, and it saturates at uN.</p>
</html>"));
end FuzzyPD;
