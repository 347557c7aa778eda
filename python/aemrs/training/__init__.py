"""Layer 5, training runs: the GA training loop and the CMA-ES reference run.

Imports ``aemrs.scoring``, ``aemrs.runs``, ``aemrs.evolve`` and ``aemrs.sim``.
"""
