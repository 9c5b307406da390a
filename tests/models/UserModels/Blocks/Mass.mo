within UserModels.Blocks;
record Mass "A point mass"
  parameter Real m = 1 "Mass";
  parameter Real x0 = 0 "Start position";
end Mass;
