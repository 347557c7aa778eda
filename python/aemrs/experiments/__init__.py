"""Layer 7, experiments: sweeps, the Table 1 reproduction, the fidelity study, the ceiling.

Many training runs and their statistics; ``executors`` says where the runs run. Imports the
layers below (``viz`` for the summary figures).
"""
