within ExporterTests.Interfaces;
partial block SISO "Single input, single output"
  input Real u(start = 1, unit = "1") "Input signal";
  output Real y(unit = "1") "Output signal";
end SISO;
