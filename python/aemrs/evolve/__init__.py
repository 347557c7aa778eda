"""Layer 2, evolution: run configs, the GA step, what a run tells observers.

Pure (no files): imports only ``aemrs.sim``.
"""
