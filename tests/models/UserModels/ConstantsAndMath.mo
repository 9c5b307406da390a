within UserModels;
model ConstantsAndMath "pi from a Constants package, functions from a local Math package"
  import UserModels.Constants.pi;
  parameter Real f = 0.5 "Frequency in Hz";
  parameter Real w = 2 * pi * f "rad/s";
  Real x(start = 0, fixed = true);
  output Real y = Math.asinh(Math.sin(w * time));
equation
  der(x) = Constants.e * w * Math.sin(w * time) "e (1 - cos(w t))";
  annotation(experiment(StopTime = 1, Interval = 0.01));
end ConstantsAndMath;
