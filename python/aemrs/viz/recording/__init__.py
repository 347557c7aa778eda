"""Rerun recordings of training runs and of single episodes.

``RerunRecorder`` is a training callback (see :mod:`aemrs.evolve.callbacks`): every generation it
replays the generation's best individual (same seed and index, so it is the path that earned
the fitness) and logs the path, heading and visited zones in the training room, the best /
mean / worst fitness and one text line, then flushes. At the end it logs the chosen
individual's test run in every test room and the Table 1 numbers. ``record_replay`` writes a
step-by-step recording of one episode.

Submodules:

* ``_rerun``: the only module that imports rerun (lazily, on first use, so ``import aemrs``
  and training without a recording never load it); the shared constants, the recording stream
  and its sinks (:func:`open_stream`), the room and episode drawing (:func:`log_room`,
  :func:`log_episode`, y-up flip transform, colours, line widths) and blueprint pieces.
* ``generations``: :class:`RerunRecorder` (a training run, generation by generation) and its
  blueprint.
* ``replay``: :func:`record_replay` and the replay blueprint.

Entity layout (room coordinates in mm, y up through one static flip transform per view):

* ``train/stage{k}/world/{walls,obstacles,start}`` static, ``.../zones`` and ``.../best``
  on the ``generation`` timeline; ``fitness`` (series best, mean, worst) and
  ``fitness/best_so_far/stage{k}`` (one series per stage); ``log``.
* ``test/room{r}/world/...`` static, ``test/table`` (markdown).
* ``replay/room/world/...`` (``.../follow`` moves with the robot, for a close-up view) and
  ``replay/{sensors,coverage,actions}`` on the ``step`` timeline.

No wall-clock timeline is logged and recording ids derive from the seed, so two runs with one
seed record the same data.
"""

# Names not in ``__all__`` are re-exported too (``X as X``), as before the split.
from aemrs.viz.recording._rerun import APP_ID, GENERATION, STEP
from aemrs.viz.recording._rerun import DEFAULT_URL as DEFAULT_URL
from aemrs.viz.recording._rerun import _grid as _grid
from aemrs.viz.recording._rerun import log_episode as log_episode
from aemrs.viz.recording._rerun import log_room as log_room
from aemrs.viz.recording._rerun import open_stream as open_stream
from aemrs.viz.recording.generations import RerunRecorder
from aemrs.viz.recording.replay import ACTION_NAMES as ACTION_NAMES
from aemrs.viz.recording.replay import record_replay

__all__ = ["APP_ID", "GENERATION", "STEP", "RerunRecorder", "record_replay"]
