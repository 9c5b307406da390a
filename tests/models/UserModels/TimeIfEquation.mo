within UserModels;
model TimeIfEquation "An if-equation on time: a time event at t = 0.5"
  parameter Real tSwitch = 0.5;
  Real x(start = 0, fixed = true);
equation
  if time < tSwitch then
    der(x) = 1;
  else
    der(x) = -2;
  end if;
  annotation(experiment(StopTime = 1, Interval = 0.01));
end TimeIfEquation;
