"""Layer 6, what a person sees: PNG figures, rerun recordings, progress bars.

Imports ``aemrs.training`` (types only) and the layers below; matplotlib and rerun are
imported when a figure or a recording is made.
"""
