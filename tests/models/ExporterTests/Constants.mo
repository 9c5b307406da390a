within ExporterTests;
package Constants "Modelica.Constants-style constants, declared locally"
  final constant Real pi = 3.14159265358979323846 "Ratio of a circle's circumference to its diameter";
  final constant Real D2R = pi/180 "Degree to radian (rad/deg)";
end Constants;
