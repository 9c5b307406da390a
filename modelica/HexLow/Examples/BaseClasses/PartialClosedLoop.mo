within HexLow.Examples.BaseClasses;
partial model PartialClosedLoop "Reference, disturbance, planner, controller and plant wired by signal name (monolithic closed loop)"
  parameter HexLow.Parameters.Table1 par "Vehicle parameters (Table 1), shared by all components"
    annotation(Dialog(group="Vehicle"));
  HexLow.Sources.Reference ref "Reference trajectory";
  HexLow.Sources.Disturbance dist "Disturbances, misoperation and wind";
  HexLow.Planner.CGPlanner planner(par=par) "Position loop, ACM, ATCGP and ALCGP";
  replaceable HexLow.Controllers.SMC ctrl(par=par) constrainedby HexLow.Interfaces.PartialController
    "Altitude and attitude controller";
  HexLow.Plant.Hexacopter plant(par=par) "Hexacopter";
  // outputs, so that a tool importing the monolithic FMU alone sees the flight
  output Real x(unit="m") = plant.x "Position x (inertial frame)";
  output Real y(unit="m") = plant.y "Position y (inertial frame)";
  output Real z(unit="m") = plant.z "Altitude, positive up";
  output Real phi(unit="rad") = plant.phi "Roll angle";
  output Real theta(unit="rad") = plant.theta "Pitch angle";
  output Real psi(unit="rad") = plant.psi "Yaw angle";
  output Real z_d(unit="m") = planner.z_d "Planned altitude (ALCGP's output)";
  output Boolean onGround = plant.onGround "= true, if the vehicle is in contact with the ground";
  output Boolean overturned = plant.overturned "= true, if a rotor disc touches the ground or the tilt exceeds tiltOverturn";
  output Real z_e(unit="m") "Altitude error z_d - z";
  output Real phiDeg(unit="deg") "Roll angle in degrees";
  output Real thetaDeg(unit="deg") "Pitch angle in degrees";
  output Real psiDeg(unit="deg") "Yaw angle in degrees";
equation
  // reference -> planner
  planner.x_ref = ref.x_ref;
  planner.y_ref = ref.y_ref;
  planner.z_ref = ref.z_ref;
  planner.psi_ref = ref.psi_ref;
  planner.vx_ref = ref.vx_ref;
  planner.vy_ref = ref.vy_ref;
  planner.vz_ref = ref.vz_ref;
  planner.ax_ref = ref.ax_ref;
  planner.ay_ref = ref.ay_ref;
  planner.az_ref = ref.az_ref;
  // measurements -> planner
  planner.x = plant.x;
  planner.y = plant.y;
  planner.z = plant.z;
  planner.vx = plant.vx;
  planner.vy = plant.vy;
  planner.vz = plant.vz;
  planner.phi = plant.phi;
  planner.theta = plant.theta;
  planner.psi = plant.psi;
  planner.U1 = ctrl.U1;
  planner.phi_mis = dist.phi_mis;
  planner.theta_mis = dist.theta_mis;
  // planner and measurements -> controller
  ctrl.z_d = planner.z_d;
  ctrl.phi_d = planner.phi_d;
  ctrl.theta_d = planner.theta_d;
  ctrl.psi_d = planner.psi_d;
  ctrl.phi_d_dot = planner.phi_d_dot;
  ctrl.theta_d_dot = planner.theta_d_dot;
  ctrl.psi_d_dot = planner.psi_d_dot;
  ctrl.vz_d = planner.vz_d;
  ctrl.az_d = planner.az_d;
  ctrl.z = plant.z;
  ctrl.vz = plant.vz;
  ctrl.phi = plant.phi;
  ctrl.theta = plant.theta;
  ctrl.psi = plant.psi;
  ctrl.phi_dot = plant.phi_dot;
  ctrl.theta_dot = plant.theta_dot;
  ctrl.psi_dot = plant.psi_dot;
  // controller and disturbances -> plant
  plant.U1 = ctrl.U1;
  plant.U2 = ctrl.U2;
  plant.U3 = ctrl.U3;
  plant.U4 = ctrl.U4;
  plant.d_z = dist.d_z;
  plant.d_phi = dist.d_phi;
  plant.d_theta = dist.d_theta;
  plant.d_psi = dist.d_psi;
  plant.wind_x = dist.wind_x;
  plant.wind_y = dist.wind_y;
  // monitoring
  z_e = planner.z_d - plant.z;
  phiDeg = plant.phi*57.2957795130823;
  thetaDeg = plant.theta*57.2957795130823;
  psiDeg = plant.psi*57.2957795130823;
  annotation(Documentation(info="<html>
<p>The signal flow of Fig. 2 as one model: the wiring is the same, name for name, as that of
the FMUs of a co-simulation, so the two can be compared. The controller is replaceable by any
block extending <code>Interfaces.PartialController</code>. The planner's ACM uses the
controller's U1 of the same instant; there is no algebraic loop because every controller's U1
depends on the measured attitude only, not on the desired one.</p>
</html>"));
end PartialClosedLoop;
