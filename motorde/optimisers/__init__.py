"""Optimisers: DE variants, selection, archive, decision making, and assembled algorithms."""
