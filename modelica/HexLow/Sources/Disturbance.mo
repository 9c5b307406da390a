within HexLow.Sources;
block Disturbance "Disturbances on the z, phi, theta, psi channels (sums of sinusoids), misoperation pulses and wind"
  import HexLow.Constants.pi;
  parameter Boolean enable = true "= true, if the sinusoidal disturbances are applied" annotation(Evaluate=true, Dialog(group="General"));
  parameter Real gain(unit="1") = 1 "Common scale factor of the four sinusoidal disturbances" annotation(Dialog(group="General"));
  parameter Real tStart(unit="s") = 0 "Time at which the sinusoidal disturbances start" annotation(Dialog(group="General"));
  parameter Real A_z1(unit="N") = 5 "Amplitude of sinusoid 1 of the force along the thrust axis disturbance" annotation(Dialog(group="d_z"));
  parameter Real w_z1(unit="rad/s", min=0) = 0.02*pi "Angular frequency of sinusoid 1 of the force along the thrust axis disturbance" annotation(Dialog(group="d_z"));
  parameter Real ph_z1(unit="rad", displayUnit="deg") = 0 "Phase of sinusoid 1 of the force along the thrust axis disturbance" annotation(Dialog(group="d_z"));
  parameter Real A_z2(unit="N") = 3 "Amplitude of sinusoid 2 of the force along the thrust axis disturbance" annotation(Dialog(group="d_z"));
  parameter Real w_z2(unit="rad/s", min=0) = pi "Angular frequency of sinusoid 2 of the force along the thrust axis disturbance" annotation(Dialog(group="d_z"));
  parameter Real ph_z2(unit="rad", displayUnit="deg") = 0 "Phase of sinusoid 2 of the force along the thrust axis disturbance" annotation(Dialog(group="d_z"));
  parameter Real A_phi1(unit="N.m") = 1.5 "Amplitude of sinusoid 1 of the roll torque disturbance" annotation(Dialog(group="d_phi"));
  parameter Real w_phi1(unit="rad/s", min=0) = 2.5*pi "Angular frequency of sinusoid 1 of the roll torque disturbance" annotation(Dialog(group="d_phi"));
  parameter Real ph_phi1(unit="rad", displayUnit="deg") = 0 "Phase of sinusoid 1 of the roll torque disturbance" annotation(Dialog(group="d_phi"));
  parameter Real A_phi2(unit="N.m") = 4 "Amplitude of sinusoid 2 of the roll torque disturbance" annotation(Dialog(group="d_phi"));
  parameter Real w_phi2(unit="rad/s", min=0) = 0.5*pi "Angular frequency of sinusoid 2 of the roll torque disturbance" annotation(Dialog(group="d_phi"));
  parameter Real ph_phi2(unit="rad", displayUnit="deg") = 1 "Phase of sinusoid 2 of the roll torque disturbance" annotation(Dialog(group="d_phi"));
  parameter Real A_theta1(unit="N.m") = 3 "Amplitude of sinusoid 1 of the pitch torque disturbance" annotation(Dialog(group="d_theta"));
  parameter Real w_theta1(unit="rad/s", min=0) = 1.5*pi "Angular frequency of sinusoid 1 of the pitch torque disturbance" annotation(Dialog(group="d_theta"));
  parameter Real ph_theta1(unit="rad", displayUnit="deg") = 2 "Phase of sinusoid 1 of the pitch torque disturbance" annotation(Dialog(group="d_theta"));
  parameter Real A_theta2(unit="N.m") = 1.5 "Amplitude of sinusoid 2 of the pitch torque disturbance" annotation(Dialog(group="d_theta"));
  parameter Real w_theta2(unit="rad/s", min=0) = 0.1*pi "Angular frequency of sinusoid 2 of the pitch torque disturbance" annotation(Dialog(group="d_theta"));
  parameter Real ph_theta2(unit="rad", displayUnit="deg") = 0 "Phase of sinusoid 2 of the pitch torque disturbance" annotation(Dialog(group="d_theta"));
  parameter Real A_psi1(unit="N.m") = 2 "Amplitude of sinusoid 1 of the yaw torque disturbance" annotation(Dialog(group="d_psi"));
  parameter Real w_psi1(unit="rad/s", min=0) = 0.8*pi "Angular frequency of sinusoid 1 of the yaw torque disturbance" annotation(Dialog(group="d_psi"));
  parameter Real ph_psi1(unit="rad", displayUnit="deg") = 0.5 "Phase of sinusoid 1 of the yaw torque disturbance" annotation(Dialog(group="d_psi"));
  parameter Real A_psi2(unit="N.m") = 1.5 "Amplitude of sinusoid 2 of the yaw torque disturbance" annotation(Dialog(group="d_psi"));
  parameter Real w_psi2(unit="rad/s", min=0) = 2*pi "Angular frequency of sinusoid 2 of the yaw torque disturbance" annotation(Dialog(group="d_psi"));
  parameter Real ph_psi2(unit="rad", displayUnit="deg") = 0 "Phase of sinusoid 2 of the yaw torque disturbance" annotation(Dialog(group="d_psi"));
  parameter Real misStart(unit="s") = 0 "Start of the misoperation pulse" annotation(Dialog(group="Misoperation"));
  parameter Real misDuration(unit="s", min=0) = 1 "Duration of the misoperation pulse (between the half-rise points)" annotation(Dialog(group="Misoperation"));
  parameter Real misRise(unit="s", min=1e-3) = 0.1 "Rise and fall time of the misoperation pulse" annotation(Dialog(group="Misoperation"));
  parameter Real misPhi(unit="rad", displayUnit="deg") = 0 "Roll command added during the misoperation pulse (0: none)" annotation(Dialog(group="Misoperation"));
  parameter Real misTheta(unit="rad", displayUnit="deg") = 0 "Pitch command added during the misoperation pulse (0: none)" annotation(Dialog(group="Misoperation"));
  parameter Real windSpeed(unit="m/s", min=0) = 0 "Mean wind speed" annotation(Dialog(group="Wind"));
  parameter Real windDirection(unit="rad", displayUnit="deg") = 0 "Direction the wind blows towards, from the x-axis" annotation(Dialog(group="Wind"));
  parameter Real windGust(unit="m/s", min=0) = 0 "Amplitude of the sinusoidal gust on the mean wind" annotation(Dialog(group="Wind"));
  parameter Real windGustFrequency(unit="rad/s", min=0) = 0.5 "Angular frequency of the gust" annotation(Dialog(group="Wind"));

  HexLow.Interfaces.RealOutput d_z(unit="N") "Disturbance force along the thrust axis"
    annotation(Placement(transformation(origin={109,78.8}, extent={{-9,-9},{9,9}})));
  HexLow.Interfaces.RealOutput d_phi(unit="N.m") "Roll disturbance torque"
    annotation(Placement(transformation(origin={109,56.2}, extent={{-9,-9},{9,9}})));
  HexLow.Interfaces.RealOutput d_theta(unit="N.m") "Pitch disturbance torque"
    annotation(Placement(transformation(origin={109,33.8}, extent={{-9,-9},{9,9}})));
  HexLow.Interfaces.RealOutput d_psi(unit="N.m") "Yaw disturbance torque"
    annotation(Placement(transformation(origin={109,11.2}, extent={{-9,-9},{9,9}})));
  HexLow.Interfaces.RealOutput phi_mis(unit="rad", displayUnit="deg") "Misoperation roll command (to the planner)"
    annotation(Placement(transformation(origin={109,-11.2}, extent={{-9,-9},{9,9}})));
  HexLow.Interfaces.RealOutput theta_mis(unit="rad", displayUnit="deg") "Misoperation pitch command (to the planner)"
    annotation(Placement(transformation(origin={109,-33.8}, extent={{-9,-9},{9,9}})));
  HexLow.Interfaces.RealOutput wind_x(unit="m/s") "Wind velocity along x (to the plant's drag)"
    annotation(Placement(transformation(origin={109,-56.2}, extent={{-9,-9},{9,9}})));
  HexLow.Interfaces.RealOutput wind_y(unit="m/s") "Wind velocity along y (to the plant's drag)"
    annotation(Placement(transformation(origin={109,-78.8}, extent={{-9,-9},{9,9}})));

  Real active(unit="1") "1 once the sinusoidal disturbances are on, else 0";
  Real pulse(unit="1") "Smooth misoperation pulse shape in [0, 1]";
  Real windMagnitude(unit="m/s") "Wind speed including the gust";
equation
  active = if enable and time >= tStart then gain else 0;  // a time event at tStart
  d_z = active*(A_z1*sin(w_z1*time + ph_z1) + A_z2*sin(w_z2*time + ph_z2));
  d_phi = active*(A_phi1*sin(w_phi1*time + ph_phi1) + A_phi2*sin(w_phi2*time + ph_phi2));
  d_theta = active*(A_theta1*sin(w_theta1*time + ph_theta1) + A_theta2*sin(w_theta2*time + ph_theta2));
  d_psi = active*(A_psi1*sin(w_psi1*time + ph_psi1) + A_psi2*sin(w_psi2*time + ph_psi2));
  pulse = HexLow.Functions.smoothStep((time - misStart)/misRise + 0.5)
    - HexLow.Functions.smoothStep((time - misStart - misDuration)/misRise + 0.5);
  phi_mis = misPhi*pulse;
  theta_mis = misTheta*pulse;
  windMagnitude = windSpeed + windGust*sin(windGustFrequency*time);
  wind_x = windMagnitude*cos(windDirection);
  wind_y = windMagnitude*sin(windDirection);
  annotation(Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Rectangle(extent={{-100,100},{100,-100}}, lineColor={0,0,127}, fillColor={255,255,255},
        fillPattern=FillPattern.Solid),
      Text(extent={{-150,150},{150,122}}, textString="%name", textColor={0,0,255}),
      Line(points={{-80,0},{-60,40},{-40,0},{-20,-40},{0,0},{20,40},{40,0},{60,-40},{80,0}}, color={0,0,127}, smooth=Smooth.Bezier),
      Text(extent={{-90,90},{90,50}}, textString="d, wind", textColor={0,0,127})}),
    Documentation(info="<html>
<p>The paper describes its disturbances only as sinusoids with amplitudes in [1.5, 8] (N.m) and
frequencies in [0.02*pi, 2.5*pi] rad/s on the four channels z, phi, theta, psi (Fig. 3 is not
reproducible). Here each channel is a sum of two sinusoids, A1 sin(w1 t + ph1) + A2 sin(w2 t + ph2);
the defaults have peaks of at most 8 and cover both ends of the frequency range:</p>
<ul>
<li>d_z = 5 sin(0.02 pi t) + 3 sin(pi t) N (a force along the thrust axis),</li>
<li>d_phi = 1.5 sin(2.5 pi t) + 4 sin(0.5 pi t + 1) N.m,</li>
<li>d_theta = 3 sin(1.5 pi t + 2) + 1.5 sin(0.1 pi t) N.m,</li>
<li>d_psi = 2 sin(0.8 pi t + 0.5) + 1.5 sin(2 pi t) N.m.</li>
</ul>
<p>The misoperation is a smooth pulse (quintic edges of length misRise, centred on misStart and
misStart + misDuration) added to the roll and pitch commands in the planner, before the
close-to-ground planners, as an operator's wrong stick input would be. Its amplitude is 0 by default.
The wind (default none) is a velocity for the plant's linear drag, mean plus a sinusoidal gust.</p>
</html>"));
end Disturbance;
