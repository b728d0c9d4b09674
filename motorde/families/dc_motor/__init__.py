"""The DC-motor paper's family (IEEE Access 2017, Exp 1-4): on-line tuning of a drifting DC motor by MDE-IIP-NDSM."""
