"""After a run: the results file, spectra and gear lines, comparison with measurements, field-data readers, figures."""
