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
  Real z_e(unit="m") "Altitude error z_d - z";
  Real phiDeg(unit="deg") "Roll angle in degrees";
  Real thetaDeg(unit="deg") "Pitch angle in degrees";
  Real psiDeg(unit="deg") "Yaw angle in degrees";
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
