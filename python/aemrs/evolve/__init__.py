"""Layer 2, evolution: run configs, the strategies (GA, CMA-ES), what a run tells observers.

Pure (no files): imports only ``aemrs.sim`` (and the optional ``cma``).
"""
