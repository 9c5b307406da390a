within HexLow;
package Functions "Scalar helper functions (algorithm sections of assignments and if-statements only)"
  annotation(Documentation(info="<html><p>Pure functions used by the blocks. They contain no
for-loops so that the front end can inline them.</p></html>"));
end Functions;
