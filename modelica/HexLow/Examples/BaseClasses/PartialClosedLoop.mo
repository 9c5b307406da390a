within HexLow.Examples.BaseClasses;
partial model PartialClosedLoop "Reference, disturbance, planner, controller and plant wired with connect() as in Fig. 2 (monolithic closed loop)"
  parameter HexLow.Parameters.Table1 par "Vehicle parameters (Table 1), shared by all components"
    annotation(Dialog(group="Vehicle"));
  HexLow.Sources.Reference ref "Reference trajectory"
    annotation(Placement(transformation(extent={{-230,-30},{-190,50}})));
  HexLow.Sources.Disturbance dist "Disturbances, misoperation and wind"
    annotation(Placement(transformation(extent={{110,100},{190,140}})));
  HexLow.Planner.CGPlanner planner(par=par) "Position loop, ACM, ATCGP and ALCGP"
    annotation(Placement(transformation(extent={{-150,-30},{-70,50}})));
  replaceable HexLow.Controllers.SMC ctrl(par=par) constrainedby HexLow.Interfaces.PartialController
    "Altitude and attitude controller"
    annotation(Placement(transformation(extent={{-20,-30},{60,50}})));
  HexLow.Plant.Hexacopter plant(par=par) "Hexacopter"
    annotation(Placement(transformation(extent={{110,-30},{190,50}})));
  // outputs, so that a tool importing the monolithic FMU alone sees the flight
  output Real x(unit="m") = plant.x "Position x (inertial frame)";
  output Real y(unit="m") = plant.y "Position y (inertial frame)";
  output Real z(unit="m") = plant.z "Altitude, positive up";
  output Real phi(unit="rad", displayUnit="deg") = plant.phi "Roll angle";
  output Real theta(unit="rad", displayUnit="deg") = plant.theta "Pitch angle";
  output Real psi(unit="rad", displayUnit="deg") = plant.psi "Yaw angle";
  output Real z_d(unit="m") = planner.z_d "Planned altitude (ALCGP's output)";
  output Boolean onGround = plant.onGround "= true, if the vehicle is in contact with the ground";
  output Boolean overturned = plant.overturned "= true, if a rotor disc touches the ground or the tilt exceeds tiltOverturn";
  output Real z_e(unit="m") "Altitude error z_d - z";
  output Real phiDeg(unit="deg") "Roll angle in degrees";
  output Real thetaDeg(unit="deg") "Pitch angle in degrees";
  output Real psiDeg(unit="deg") "Yaw angle in degrees";
equation
  // the signal flow of Fig. 2: reference -> planner (ACM, ATCGP, ALCGP) -> controller -> plant,
  // the measurements fed back to the planner and the controller, the thrust to the ACM
  connect(ref.x_ref, planner.x_ref)
    annotation(Line(points={{-188.7,42.7},{-184.7,42.7},{-184.7,42.4},{-152.9,42.4}}, color={0,0,127}));
  connect(ref.y_ref, planner.y_ref)
    annotation(Line(points={{-188.7,36.2},{-182.2,36.2},{-182.2,35.2},{-152.9,35.2}}, color={0,0,127}));
  connect(ref.z_ref, planner.z_ref)
    annotation(Line(points={{-188.7,29.6},{-179.7,29.6},{-179.7,28},{-152.9,28}}, color={0,0,127}));
  connect(ref.psi_ref, planner.psi_ref)
    annotation(Line(points={{-188.7,23.1},{-177.2,23.1},{-177.2,20.8},{-152.9,20.8}}, color={0,0,127}));
  connect(ref.vx_ref, planner.vx_ref)
    annotation(Line(points={{-188.7,16.5},{-174.7,16.5},{-174.7,13.6},{-152.9,13.6}}, color={0,0,127}));
  connect(ref.vy_ref, planner.vy_ref)
    annotation(Line(points={{-188.7,10},{-172.2,10},{-172.2,6.4},{-152.9,6.4}}, color={0,0,127}));
  connect(ref.vz_ref, planner.vz_ref)
    annotation(Line(points={{-188.7,3.5},{-169.7,3.5},{-169.7,-0.8},{-152.9,-0.8}}, color={0,0,127}));
  connect(ref.ax_ref, planner.ax_ref)
    annotation(Line(points={{-188.7,-9.6},{-167.2,-9.6},{-167.2,-8},{-152.9,-8}}, color={0,0,127}));
  connect(ref.ay_ref, planner.ay_ref)
    annotation(Line(points={{-188.7,-16.2},{-164.7,-16.2},{-164.7,-15.2},{-152.9,-15.2}}, color={0,0,127}));
  connect(ref.az_ref, planner.az_ref)
    annotation(Line(points={{-188.7,-22.7},{-162.2,-22.7},{-162.2,-22.4},{-152.9,-22.4}}, color={0,0,127}));
  connect(plant.x, planner.x)
    annotation(Line(points={{192.4,43},{200,43},{200,-50},{-142.4,-50},{-142.4,-32.9}}, color={0,0,127}));
  connect(plant.y, planner.y)
    annotation(Line(points={{192.4,37},{202.5,37},{202.5,-53},{-135.2,-53},{-135.2,-32.9}}, color={0,0,127}));
  connect(plant.z, planner.z)
    annotation(Line(points={{192.4,31},{205,31},{205,-56},{-128,-56},{-128,-32.9}}, color={0,0,127}));
  connect(plant.vx, planner.vx)
    annotation(Line(points={{192.4,25},{207.5,25},{207.5,-59},{-120.8,-59},{-120.8,-32.9}}, color={0,0,127}));
  connect(plant.vy, planner.vy)
    annotation(Line(points={{192.4,19},{210,19},{210,-62},{-113.6,-62},{-113.6,-32.9}}, color={0,0,127}));
  connect(plant.vz, planner.vz)
    annotation(Line(points={{192.4,13},{212.5,13},{212.5,-65},{-106.4,-65},{-106.4,-32.9}}, color={0,0,127}));
  connect(plant.phi, planner.phi)
    annotation(Line(points={{192.4,7},{215,7},{215,-68},{-99.2,-68},{-99.2,-32.9}}, color={0,0,127}));
  connect(plant.theta, planner.theta)
    annotation(Line(points={{192.4,1},{217.5,1},{217.5,-71},{-92,-71},{-92,-32.9}}, color={0,0,127}));
  connect(plant.psi, planner.psi)
    annotation(Line(points={{192.4,-5},{220,-5},{220,-74},{-84.8,-74},{-84.8,-32.9}}, color={0,0,127}));
  connect(ctrl.U1, planner.U1)
    annotation(Line(points={{64,38.8},{72,38.8},{72,-95},{-77.6,-95},{-77.6,-32.9}}, color={0,0,127}));
  connect(dist.phi_mis, planner.phi_mis)
    annotation(Line(points={{193.6,117.8},{199.6,117.8},{199.6,150},{-142,150},{-142,53.2}}, color={0,0,127}));
  connect(dist.theta_mis, planner.theta_mis)
    annotation(Line(points={{193.6,113.2},{202.1,113.2},{202.1,153},{-134,153},{-134,53.2}}, color={0,0,127}));
  connect(planner.z_d, ctrl.z_d)
    annotation(Line(points={{-66.8,42},{-23.2,42}}, color={0,0,127}));
  connect(planner.phi_d, ctrl.phi_d)
    annotation(Line(points={{-66.8,34},{-23.2,34}}, color={0,0,127}));
  connect(planner.theta_d, ctrl.theta_d)
    annotation(Line(points={{-66.8,26},{-23.2,26}}, color={0,0,127}));
  connect(planner.psi_d, ctrl.psi_d)
    annotation(Line(points={{-66.8,18},{-23.2,18}}, color={0,0,127}));
  connect(planner.phi_d_dot, ctrl.phi_d_dot)
    annotation(Line(points={{-66.8,10},{-23.2,10}}, color={0,0,127}));
  connect(planner.theta_d_dot, ctrl.theta_d_dot)
    annotation(Line(points={{-66.8,2},{-23.2,2}}, color={0,0,127}));
  connect(planner.psi_d_dot, ctrl.psi_d_dot)
    annotation(Line(points={{-66.8,-6},{-23.2,-6}}, color={0,0,127}));
  connect(planner.vz_d, ctrl.vz_d)
    annotation(Line(points={{-66.8,-14},{-23.2,-14}}, color={0,0,127}));
  connect(planner.az_d, ctrl.az_d)
    annotation(Line(points={{-66.8,-22},{-23.2,-22}}, color={0,0,127}));
  connect(plant.z, ctrl.z)
    annotation(Line(points={{192.4,31},{205,31},{205,-56},{-11.5,-56},{-11.5,-33.6}}, color={0,0,127}));
  connect(plant.vz, ctrl.vz)
    annotation(Line(points={{192.4,13},{212.5,13},{212.5,-65},{-2.5,-65},{-2.5,-33.6}}, color={0,0,127}));
  connect(plant.phi, ctrl.phi)
    annotation(Line(points={{192.4,7},{215,7},{215,-68},{6.5,-68},{6.5,-33.6}}, color={0,0,127}));
  connect(plant.theta, ctrl.theta)
    annotation(Line(points={{192.4,1},{217.5,1},{217.5,-71},{15.5,-71},{15.5,-33.6}}, color={0,0,127}));
  connect(plant.psi, ctrl.psi)
    annotation(Line(points={{192.4,-5},{220,-5},{220,-74},{24.5,-74},{24.5,-33.6}}, color={0,0,127}));
  connect(plant.phi_dot, ctrl.phi_dot)
    annotation(Line(points={{192.4,-11},{222.5,-11},{222.5,-77},{33.5,-77},{33.5,-33.6}}, color={0,0,127}));
  connect(plant.theta_dot, ctrl.theta_dot)
    annotation(Line(points={{192.4,-17},{225,-17},{225,-80},{42.5,-80},{42.5,-33.6}}, color={0,0,127}));
  connect(plant.psi_dot, ctrl.psi_dot)
    annotation(Line(points={{192.4,-23},{227.5,-23},{227.5,-83},{51.5,-83},{51.5,-33.6}}, color={0,0,127}));
  connect(ctrl.U1, plant.U1)
    annotation(Line(points={{64,38.8},{68,38.8},{68,37},{106,37}}, color={0,0,127}));
  connect(ctrl.U2, plant.U2)
    annotation(Line(points={{64,24.4},{70.5,24.4},{70.5,19},{106,19}}, color={0,0,127}));
  connect(ctrl.U3, plant.U3)
    annotation(Line(points={{64,10},{73,10},{73,1},{106,1}}, color={0,0,127}));
  connect(ctrl.U4, plant.U4)
    annotation(Line(points={{64,-4.4},{75.5,-4.4},{75.5,-17},{106,-17}}, color={0,0,127}));
  connect(dist.d_z, plant.d_z)
    annotation(Line(points={{193.6,135.8},{206,135.8},{206,64},{120,64},{120,54}}, color={0,0,127}));
  connect(dist.d_phi, plant.d_phi)
    annotation(Line(points={{193.6,131.2},{208.5,131.2},{208.5,67},{132,67},{132,54}}, color={0,0,127}));
  connect(dist.d_theta, plant.d_theta)
    annotation(Line(points={{193.6,126.8},{211,126.8},{211,70},{144,70},{144,54}}, color={0,0,127}));
  connect(dist.d_psi, plant.d_psi)
    annotation(Line(points={{193.6,122.2},{213.5,122.2},{213.5,73},{156,73},{156,54}}, color={0,0,127}));
  connect(dist.wind_x, plant.wind_x)
    annotation(Line(points={{193.6,108.8},{216,108.8},{216,76},{168,76},{168,54}}, color={0,0,127}));
  connect(dist.wind_y, plant.wind_y)
    annotation(Line(points={{193.6,104.2},{218.5,104.2},{218.5,79},{180,79},{180,54}}, color={0,0,127}));

  // monitoring
  z_e = planner.z_d - plant.z;
  phiDeg = plant.phi*HexLow.Constants.R2D;
  thetaDeg = plant.theta*HexLow.Constants.R2D;
  psiDeg = plant.psi*HexLow.Constants.R2D;
  annotation(Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Ellipse(extent={{-100,-100},{100,100}}, lineColor={75,138,73}, fillColor={255,255,255}, fillPattern=FillPattern.Solid),
      Polygon(points={{-36,60},{64,0},{-36,-60},{-36,60}}, lineColor={0,0,255}, fillColor={75,138,73},
        pattern=LinePattern.None, fillPattern=FillPattern.Solid)}),
    Diagram(coordinateSystem(preserveAspectRatio=false, extent={{-240,-160},{240,170}}), graphics={
      Text(extent={{-236,168},{-60,156}}, textString="Fig. 2: integrated control scheme with CG planners",
        textColor={0,0,0}, horizontalAlignment=TextAlignment.Left),
      Text(extent={{-236,-120},{236,-132}}, textString="measurements (GPS, altimeter, gyroscope; AVC in the plant) fed back",
        textColor={95,95,95})}),
    Documentation(info="<html>
<p>The signal flow of Fig. 2 as one model, its diagram the figure: the reference (DT) feeds the
planner (ACM, ATCGP, ALCGP), whose desired altitude and attitude go to the controller (PL-SMC and
AL-SMC, or a baseline), whose thrust and torques drive the plant (the UAV, with the AVC); the
measured position, attitude and Euler-angle rates are fed back to the planner and the controller,
the thrust to the ACM; the disturbances act on the plant, the misoperation on the planner's
output. Every connection joins a <code>RealOutput</code> to a <code>RealInput</code> of the same
name, so the wiring is the same, name for name, as that of the FMUs of a co-simulation
(<code>fmuexport</code> derives the <code>.ssd</code> from these <code>connect()</code>
equations), and the two can be compared. The controller is replaceable by any
block extending <code>Interfaces.PartialController</code>. The planner's ACM uses the
controller's U1 of the same instant; there is no algebraic loop because every controller's U1
depends on the measured attitude only, not on the desired one.</p>
</html>"));
end PartialClosedLoop;
