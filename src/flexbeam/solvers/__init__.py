"""flexbeam.solvers: time integration: step control, the compiled step loops, the SciPy methods."""
