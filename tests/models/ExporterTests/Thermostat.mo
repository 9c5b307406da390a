within ExporterTests;
model Thermostat "A two-point controller with hysteresis (when/elsewhen), edge, change and initial()"
  parameter Real TLow(unit = "K") = 19 "Switch on below";
  parameter Real THigh(unit = "K") = 21 "Switch off above";
  Real T(unit = "K", start = 20, fixed = true) "Temperature, +-1 K/s";
  Boolean on(start = true, fixed = true) "= true, if heating";
  Integer switches(start = 0, fixed = true) "Number of switchings";
  Integer switchedOn(start = 0, fixed = true) "Number of rising edges of on";
  discrete Real TStart(unit = "K", start = 0, fixed = true) "T at initialization";
  Boolean changing "change(on): true only at the events where on changes";
  Boolean hot "= true, if T > 20.5: a relation in an equation, frozen between its events";
equation
  der(T) = if on then 1 else -1;
  when T > THigh then
    on = false;
    switches = pre(switches) + 1;
  elsewhen T < TLow then
    on = true;
    switches = pre(switches) + 1;
  end when;
  when edge(on) then
    switchedOn = pre(switchedOn) + 1;
  end when;
  when initial() then
    TStart = T;
  end when;
  changing = change(on);
  hot = T > 20.5;
  annotation(experiment(StopTime = 6, Interval = 0.01, Tolerance = 1e-8));
end Thermostat;
