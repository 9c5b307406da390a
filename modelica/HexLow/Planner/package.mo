within HexLow;
package Planner "Outer position loop, attitude calculation (ACM) and close-to-ground planners (ATCGP, ALCGP)"
  annotation(Documentation(info="<html><p>One block, <code>CGPlanner</code>, exported as one FMU.</p></html>"));
end Planner;
