within ;
package HexLow "Hexacopter low-altitude flight control: Chen, Zhang, Zhuang, Hu (IEEE Access 7, 2019)"
  annotation(version="1.0.0", versionDate="2026-12-19",
    Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Rectangle(extent={{-100,-100},{100,100}}, lineColor={200,200,200}, fillColor={248,248,248},
        fillPattern=FillPattern.HorizontalCylinder, radius=25),
      Ellipse(extent={{-62,42},{-22,2}}, lineColor={0,0,127}, fillColor={215,230,255}, fillPattern=FillPattern.Solid),
      Ellipse(extent={{22,42},{62,2}}, lineColor={0,0,127}, fillColor={215,230,255}, fillPattern=FillPattern.Solid),
      Line(points={{-42,22},{42,22}}, color={95,95,95}, thickness=0.5),
      Line(points={{-80,-60},{80,-60}}, color={135,135,135}, thickness=0.5),
      Text(extent={{-80,-10},{80,-50}}, textString="HexLow", textColor={0,0,127})}),
    Documentation(info="<html>
<p>HexLow reproduces the control scheme of Y. Chen, G. Zhang, Y. Zhuang, H. Hu,
<em>Autonomous Flight Control for Multi-Rotor UAVs Flying at Low Altitude</em>,
IEEE Access 7 (2019): a six-rotor rigid body, the close-to-ground planners ATCGP and ALCGP
with the attitude calculation module ACM, and three interchangeable controllers
(sliding mode PL-SMC/AL-SMC, PID, fuzzy).</p>
<h4>Structure</h4>
<ul>
<li><code>Parameters.Table1</code>: the vehicle data of Table 1 (SI units).</li>
<li><code>Plant.Hexacopter</code>: rotor model (1), mixer K (2), rigid body (3)-(4), disturbance
inputs (5)-(6), rotor limits, continuous ground contact; <code>Plant.Allocation</code> maps
U to the squared rotor speeds through the pseudo-inverse of K.</li>
<li><code>Planner.CGPlanner</code>: outer position loop, ACM (22)-(23), ATCGP (11), ALCGP (12)-(13).</li>
<li><code>Controllers.SMC</code>, <code>Controllers.PID</code>, <code>Controllers.FLC</code>, all
extending <code>Interfaces.PartialController</code>.</li>
<li><code>Sources.Reference</code> (waypoint trajectory) and <code>Sources.Disturbance</code>
(sums of sinusoids, misoperation pulses, wind).</li>
<li><code>Examples</code>: monolithic closed loops of the paper's cases.</li>
</ul>
<h4>Conventions</h4>
<ul>
<li>z is altitude, positive up; the vehicle rests on the ground at z = 0. The paper's text says
NED, but its equations (5) and (11) need z up.</li>
<li>Euler angles ZYX (psi, theta, phi); body rates p, q, r; errors are desired - actual.</li>
<li>Every block is causal: its inputs and outputs are the connectors
<code>Interfaces.RealInput</code>, <code>Interfaces.RealOutput</code> and
<code>Interfaces.BooleanOutput</code> (the Modelica Standard Library's, declared here so that HexLow
needs no other library), so that every top-level block can be exported as an FMU whose variables
are the connectors' names, and the examples are wired with <code>connect()</code>.</li>
<li>Angles are in rad with <code>displayUnit=\"deg\"</code>; the closed loops keep their outputs
<code>phiDeg</code>, <code>thetaDeg</code>, <code>psiDeg</code> because the FMUs' interfaces
(docs/integrators.md) and the cross-check references name them.</li>
<li>Derived parameters are <code>final</code>; the structural switches (<code>useATCGP</code>,
<code>limitRotors</code>, ...) carry <code>Evaluate=true</code>, which tells a Modelica tool it
may fix them at translation; the FMUs keep them as parameters set before initialization.</li>
<li>Interpretations of the paper and the gains chosen are listed in <code>docs/paper-notes.md</code>.</li>
</ul>
</html>", revisions="<html>
<table border=\"1\" cellspacing=\"0\" cellpadding=\"2\">
<tr><th>Version</th><th>Date</th><th>Changes</th></tr>
<tr><td>1.0.0</td><td>2026-12-19</td><td>A library for graphical editors: causal connectors
(<code>Interfaces.RealInput</code>, <code>RealOutput</code>, <code>BooleanOutput</code>) with
<code>Placement</code>s on every block, an <code>Icon</code> on every block, record and example, the
examples wired with <code>connect()</code> so that their diagram is Fig. 2; <code>displayUnit=\"deg\"</code>
on angles; the fuzzy PD's scalings in the units of their channel; derived parameters <code>final</code>;
<code>Evaluate=true</code> on the structural switches. The FMUs' variable names and results are
unchanged.</td></tr>
<tr><td>0.9</td><td>2026-12-19</td><td>ALCGP as eq (12) with the same parameters in every scenario; the
misoperation enters after the CG planners; events for every switch (ground contact, overturn,
landing cut, ATCGP, ALCGP latches).</td></tr>
<tr><td>0.1</td><td>2026-12-14</td><td>First version: plant, CG planners, SMC, PID and FLC, the paper's
cases as examples.</td></tr>
</table>
</html>"));
end HexLow;
