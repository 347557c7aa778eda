"""Layer 1, the simulation: rooms by spec, the model's choices, seeding, errors, the build.

Imports only ``aemrs._core`` (the compiled simulator).
"""
