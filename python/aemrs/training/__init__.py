"""Layer 5, training runs: the one runner of both strategies (GA, CMA-ES), the CMA-ES runs.

Imports ``aemrs.scoring``, ``aemrs.runs``, ``aemrs.evolve`` and ``aemrs.sim``.
"""
