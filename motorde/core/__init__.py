"""Contracts shared by every part of motorde: problems, populations, seeding and config errors."""
