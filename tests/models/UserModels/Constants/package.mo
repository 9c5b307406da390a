within UserModels;
package Constants "Modelica.Constants-style constants, declared locally"
  final constant Real pi = 2 * Math.asin(1.0) "3.14159...";
  final constant Real e = Math.exp(1.0) "2.71828...";
  final constant Real g_n = 9.80665 "Standard acceleration of gravity";
end Constants;
