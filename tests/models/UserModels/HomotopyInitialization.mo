within UserModels;
model HomotopyInitialization
  "homotopy(actual, simplified) in an implicit equation with three solutions: the initialization continues from the simplified one"
  parameter Real V0 = 1000 "gain of the limiter";
  parameter Real u = 0.005 "input: Newton from y = 0 starts on the linear piece";
  Real y "y = limit(V0*(y/2 - u)): -15, 15 and 2*V0*u/(V0 - 2); the simplified expression picks -15";
  Real x(start = 0, fixed = true);
equation
  y = homotopy(actual = smooth(0, noEvent(if V0*(y/2 - u) > 15 then 15
                                          else if V0*(y/2 - u) < -15 then -15 else V0*(y/2 - u))),
               simplified = -15);
  der(x) = y "x = -15*t";
  annotation(experiment(StopTime = 1, Interval = 0.01));
end HomotopyInitialization;
