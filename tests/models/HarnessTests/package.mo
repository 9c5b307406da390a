within;
package HarnessTests "Small models that exercise the co-simulation master (tests/test_harness_foreign.py)"
  annotation(Documentation(info = "<html><p>Each model is exported as an FMU by the tests and run in
pyharness: units, start values, Integer and Boolean signals, the Gauss-Seidel order, Model Exchange.</p></html>"));
end HarnessTests;
