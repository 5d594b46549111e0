"""Data shipped with the package: robots (sim/), behaviour and mood configs (configs/), hardware files (hardware/)."""
