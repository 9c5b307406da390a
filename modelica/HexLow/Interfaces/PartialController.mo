within HexLow.Interfaces;
partial block PartialController "Altitude and attitude tracking controller: (z_d, eta_d, measurements) -> (U1, U2, U3, U4)"
  parameter HexLow.Parameters.Table1 par "Vehicle parameters (Table 1)" annotation(Dialog(group="Vehicle"));
  parameter Real zLand(unit="m", min=0) = 0.02
    "Thrust is cut when z_d and z are both below this height and the sink rate is small"
    annotation(Dialog(group="Landing"));
  parameter Real vLand(unit="m/s", min=0) = 0.3
    "Largest |vz| at which the vehicle counts as landed" annotation(Dialog(group="Landing"));
  parameter Real U1min(unit="N", min=0) = 0
    "Smallest thrust command in flight, before the landing cut (a flight controller's minimum collective; 0: none)"
    annotation(Dialog(group="Limits"));
  parameter Real U1max(unit="N", min=0) = 1e4
    "Largest thrust command in flight (a flight controller's maximum collective; the default never binds)"
    annotation(Dialog(group="Limits"));
  parameter Real cosTiltMin(unit="1", min=0.1, max=1) = 0.5
    "Lower bound on cos(phi)*cos(theta) in the thrust tilt compensation" annotation(Dialog(group="Limits"));

  HexLow.Interfaces.RealInput z_d(unit="m", start=0) "Desired altitude (positive up)"
    annotation(Placement(transformation(origin={-108,80}, extent={{-8,-8},{8,8}})));
  HexLow.Interfaces.RealInput phi_d(unit="rad", displayUnit="deg", start=0) "Desired roll angle"
    annotation(Placement(transformation(origin={-108,60}, extent={{-8,-8},{8,8}})));
  HexLow.Interfaces.RealInput theta_d(unit="rad", displayUnit="deg", start=0) "Desired pitch angle"
    annotation(Placement(transformation(origin={-108,40}, extent={{-8,-8},{8,8}})));
  HexLow.Interfaces.RealInput psi_d(unit="rad", displayUnit="deg", start=0) "Desired yaw angle"
    annotation(Placement(transformation(origin={-108,20}, extent={{-8,-8},{8,8}})));
  HexLow.Interfaces.RealInput phi_d_dot(unit="rad/s", start=0) "Desired roll rate (feed-forward, 0 if unknown)"
    annotation(Placement(transformation(origin={-108,0}, extent={{-8,-8},{8,8}})));
  HexLow.Interfaces.RealInput theta_d_dot(unit="rad/s", start=0) "Desired pitch rate (feed-forward, 0 if unknown)"
    annotation(Placement(transformation(origin={-108,-20}, extent={{-8,-8},{8,8}})));
  HexLow.Interfaces.RealInput psi_d_dot(unit="rad/s", start=0) "Desired yaw rate (feed-forward, 0 if unknown)"
    annotation(Placement(transformation(origin={-108,-40}, extent={{-8,-8},{8,8}})));
  HexLow.Interfaces.RealInput vz_d(unit="m/s", start=0) "Desired vertical velocity (feed-forward, 0 if unknown)"
    annotation(Placement(transformation(origin={-108,-60}, extent={{-8,-8},{8,8}})));
  HexLow.Interfaces.RealInput az_d(unit="m/s2", start=0) "Desired vertical acceleration (feed-forward, 0 if unknown)"
    annotation(Placement(transformation(origin={-108,-80}, extent={{-8,-8},{8,8}})));
  HexLow.Interfaces.RealInput z(unit="m", start=0) "Measured altitude"
    annotation(Placement(transformation(origin={-78.8,-109}, extent={{-9,-9},{9,9}}, rotation=90)));
  HexLow.Interfaces.RealInput vz(unit="m/s", start=0) "Measured vertical velocity"
    annotation(Placement(transformation(origin={-56.2,-109}, extent={{-9,-9},{9,9}}, rotation=90)));
  HexLow.Interfaces.RealInput phi(unit="rad", displayUnit="deg", start=0) "Measured roll angle"
    annotation(Placement(transformation(origin={-33.8,-109}, extent={{-9,-9},{9,9}}, rotation=90)));
  HexLow.Interfaces.RealInput theta(unit="rad", displayUnit="deg", start=0) "Measured pitch angle"
    annotation(Placement(transformation(origin={-11.2,-109}, extent={{-9,-9},{9,9}}, rotation=90)));
  HexLow.Interfaces.RealInput psi(unit="rad", displayUnit="deg", start=0) "Measured yaw angle"
    annotation(Placement(transformation(origin={11.2,-109}, extent={{-9,-9},{9,9}}, rotation=90)));
  HexLow.Interfaces.RealInput phi_dot(unit="rad/s", start=0) "Measured roll rate (Euler-angle rate, AVC)"
    annotation(Placement(transformation(origin={33.8,-109}, extent={{-9,-9},{9,9}}, rotation=90)));
  HexLow.Interfaces.RealInput theta_dot(unit="rad/s", start=0) "Measured pitch rate (Euler-angle rate, AVC)"
    annotation(Placement(transformation(origin={56.2,-109}, extent={{-9,-9},{9,9}}, rotation=90)));
  HexLow.Interfaces.RealInput psi_dot(unit="rad/s", start=0) "Measured yaw rate (Euler-angle rate, AVC)"
    annotation(Placement(transformation(origin={78.8,-109}, extent={{-9,-9},{9,9}}, rotation=90)));

  HexLow.Interfaces.RealOutput U1(unit="N") "Total thrust command"
    annotation(Placement(transformation(origin={110,72}, extent={{-10,-10},{10,10}})));
  HexLow.Interfaces.RealOutput U2(unit="N.m") "Roll torque command"
    annotation(Placement(transformation(origin={110,36}, extent={{-10,-10},{10,10}})));
  HexLow.Interfaces.RealOutput U3(unit="N.m") "Pitch torque command"
    annotation(Placement(transformation(origin={110,0}, extent={{-10,-10},{10,10}})));
  HexLow.Interfaces.RealOutput U4(unit="N.m") "Yaw torque command"
    annotation(Placement(transformation(origin={110,-36}, extent={{-10,-10},{10,10}})));
  HexLow.Interfaces.BooleanOutput landed "= true, if the vehicle is on the ground with a ground target, so that thrust is cut"
    annotation(Placement(transformation(origin={110,-72}, extent={{-10,-10},{10,10}})));
  Real landCut(unit="1")
    "Share of the thrust the landing cut removes, in [0, 1]: 1 at z <= 0 with |vz| <= vLand and z_d <= zLand";

  Real U1c(unit="N") "Thrust demanded by the control law, before the landing cut";
  Real z_e(unit="m") "Altitude error z_d - z";
  Real phi_e(unit="rad", displayUnit="deg") "Roll error phi_d - phi";
  Real theta_e(unit="rad", displayUnit="deg") "Pitch error theta_d - theta";
  Real psi_e(unit="rad", displayUnit="deg") "Yaw error psi_d - psi, wrapped to (-pi, pi]";
  Real cosTilt(unit="1") "cos(phi)*cos(theta), bounded below by cosTiltMin";
equation
  z_e = z_d - z;
  phi_e = phi_d - phi;
  theta_e = theta_d - theta;
  psi_e = HexLow.Functions.wrapAngle(psi_d - psi);
  cosTilt = max(cos(phi)*cos(theta), cosTiltMin);
  // the cut fades in over the last zLand of height and out between vLand and 2 vLand of sink
  // rate: continuous in z and vz, because a cut switched on them made the thrust toggle at
  // touchdown (cut, fall faster than vLand, thrust back), which stalls a variable-step solver
  landCut = (if z_d <= zLand then 1 else 0)*HexLow.Functions.clamp(1 - z/max(zLand, 1e-6), 0, 1)
    *HexLow.Functions.clamp(2 - abs(vz)/max(vLand, 1e-6), 0, 1);
  landed = landCut > 0.5;
  U1 = (1 - landCut)*min(max(U1c, U1min), U1max);
  annotation(Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Rectangle(extent={{-100,100},{100,-100}}, lineColor={0,0,127}, fillColor={255,255,255},
        fillPattern=FillPattern.Solid),
      Text(extent={{-150,-122},{150,-150}}, textString="%name", textColor={0,0,255})}),
    Documentation(info="<html>
<p>The common interface of <code>SMC</code>, <code>PID</code> and <code>FLC</code>: any of them can
sit in the controller slot of a closed loop or be exported as the controller FMU.</p>
<p>A concrete controller computes <code>U1c</code>, <code>U2</code>, <code>U3</code>,
<code>U4</code>. This partial block forms the errors (desired - actual, eq 7; the yaw error is
wrapped) and applies the landing cut: once the desired altitude is below <code>zLand</code>, the thrust
U1 = (1 - landCut)*min(max(U1c, U1min), U1max) (rotors cannot pull downwards; U1min, default 0, and U1max, default 1e4 N, are the minimum and maximum collective in flight that keep torque under thrust-first rotor limits, the same for every controller) fades to zero over the last
<code>zLand</code> of height (zero at z &le; 0: the vehicle stands on its landing gear), unless
the vehicle sinks faster than <code>vLand</code> (fully kept above 2 vLand). The cut is continuous
in z and vz, so that a variable-step solver does not stall on a thrust switched on and off at
touchdown; <code>landed</code> is landCut &gt; 0.5.
<code>vz_d</code>, <code>az_d</code> and the desired attitude rates <code>phi_d_dot</code>,
<code>theta_d_dot</code>, <code>psi_d_dot</code> are feed-forward inputs that default to 0; the
SMC uses the rates in its error rates (eq 25), the PID and the FLC take the derivative on the
measurement (no derivative kick) and ignore them.</p>
</html>"));
end PartialController;
