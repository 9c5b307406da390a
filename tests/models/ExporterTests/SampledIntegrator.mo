within ExporterTests;
model SampledIntegrator "when sample(0, T): a discrete integrator and a zero-order hold of sin(time)"
  parameter Real T(unit = "s", min = 1e-6) = 0.1 "Sample period";
  parameter Real u = 1 "Constant input of the integrator";
  discrete Real y(start = 0, fixed = true) "Sum of u*T over the samples so far";
  discrete Real hold(start = 0, fixed = true) "sin(time) at the last sample";
  Integer ticks(start = 0, fixed = true) "Number of samples so far";
equation
  when sample(0, T) then
    y = pre(y) + u*T;
    hold = sin(time);
    ticks = pre(ticks) + 1;
  end when;
  annotation(experiment(StopTime = 1, Interval = 0.01));
end SampledIntegrator;
