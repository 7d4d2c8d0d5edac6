"""flexbeam.terms: the physical terms of the equations: motion features, constraints, couplings, loads, momenta."""
