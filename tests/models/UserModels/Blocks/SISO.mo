within UserModels.Blocks;
partial block SISO "Single input, single output"
  RealInput u "Input";
  RealOutput y "Output";
end SISO;
