within ExporterTests;
record OscillatorParameters "Parameters of the harmonic oscillator"
  parameter Real f(unit = "Hz", min = 0) = 0.5 "Natural frequency";
  parameter Real x0(unit = "m") = 1 "Initial position";
end OscillatorParameters;
