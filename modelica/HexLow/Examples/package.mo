within HexLow;
package Examples "Monolithic closed loops of the paper's cases"
  annotation(Documentation(info="<html><p>Each example is the whole loop of Fig. 2 (reference,
disturbance, planner, controller, plant) in one model, with the scenario set by parameter
values; the same values applied to the component FMUs give the co-simulation.</p></html>"));
end Examples;
