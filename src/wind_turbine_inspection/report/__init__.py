"""Mission outputs: the run folder, summary.json and (later) report.html."""
