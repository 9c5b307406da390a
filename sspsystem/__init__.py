"""sspsystem: the SSP system model that the exporter and the harness share."""
