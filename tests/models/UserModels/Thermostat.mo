within UserModels;
model Thermostat "Hysteresis with when / elsewhen: heat to 22, cool to 18"
  Real T(start = 20, fixed = true) "Temperature";
  Boolean on(start = true, fixed = true) "Heater on";
equation
  der(T) = if on then 1 else -1;
  when T > 22 then
    on = false;
  elsewhen T < 18 then
    on = true;
  end when;
  annotation(experiment(StopTime = 12, Interval = 0.01));
end Thermostat;
