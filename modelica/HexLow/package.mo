within ;
package HexLow "Hexacopter low-altitude flight control: Chen, Zhang, Zhuang, Hu (IEEE Access 7, 2019)"
  annotation(Documentation(info="<html>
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
<li>Every block is causal (inputs and outputs, no connectors), continuous-time and free of
events, so that every top-level block can be exported as an FMU and wired by signal name.</li>
<li>Interpretations of the paper and the gains chosen are listed in <code>docs/paper-notes.md</code>.</li>
</ul>
</html>"));
end HexLow;
