within UserModels;
model NestedRecord "A nested record parameter: vehicle.body.m, vehicle.d"
  parameter Blocks.Vehicle vehicle(body(m = 2, x0 = 1), d = 4);
  Real x(start = vehicle.body.x0, fixed = true);
equation
  vehicle.body.m * der(x) = -vehicle.d * x "x = x0 exp(-d t / m)";
  annotation(experiment(StopTime = 1, Interval = 0.01));
end NestedRecord;
