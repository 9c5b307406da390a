within UserModels.Blocks;
record Vehicle "Nested record: a body and a damping"
  parameter Mass body;
  parameter Real d = 0 "Damping";
end Vehicle;
