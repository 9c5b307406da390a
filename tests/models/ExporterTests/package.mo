within ;
package ExporterTests "Models with analytic answers, one per construct the exporter must handle"
  annotation(Documentation(info="<html><p>Test models of the HexLow exporter. Each has an
analytic solution that tests/test_exporter.py compares against.</p></html>"));
end ExporterTests;
