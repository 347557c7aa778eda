"""A training callback for the tests: Ctrl-C at a chosen generation."""

from aemrs.evolve.callbacks import TrainCallback


class StopAt(TrainCallback):
    """Ctrl-C once generation ``generation`` is finished and checkpointed (by then committed).

    Subclassing ``TrainCallback`` gives the other methods' no-op defaults.
    """

    def __init__(self, generation: int) -> None:
        self.generation = generation

    def on_generation(self, record) -> None:
        if record.generation == self.generation:
            raise KeyboardInterrupt
