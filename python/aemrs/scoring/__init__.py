"""Layer 4, scoring: a genome tested in rooms, Table 1 rows, the paper's values.

Imports ``aemrs.runs``, ``aemrs.evolve`` and ``aemrs.sim``.
"""
