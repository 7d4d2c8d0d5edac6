"""flexbeam.frontend: scenario files, result files, comparisons and the command line."""
