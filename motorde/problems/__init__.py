"""Optimisation problems: objectives, constraints and sensitivities."""
