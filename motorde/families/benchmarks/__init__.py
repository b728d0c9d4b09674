"""Static benchmarks with known fronts (ZDT1-3, TNK, SRN): NSGA-II, PSO and the DE variants off-line."""
