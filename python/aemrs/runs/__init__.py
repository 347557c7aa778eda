"""Layer 3, the run folder: its files, the saved genome, the run document, the checks.

Imports ``aemrs.evolve`` and ``aemrs.sim``. Every name of ``files``, ``genome`` and
``run_dir`` is handed on here (``aemrs.runs.load_genome``, ``aemrs.runs.CONFIG``, ...);
code inside aemrs imports the defining module, which is also where a test patches one.
"""

from aemrs.runs.files import (
    BEST,
    CHECKPOINT,
    CHECKPOINT_VERSION,
    CONFIG,
    HISTORY,
    HISTORY_FIELDS,
    TABLE_CSV,
    TABLE_MD,
    append_history,
    atomic_write_bytes,
    atomic_write_text,
    history_seconds,
    load_checkpoint,
    read_history,
    read_json,
    save_checkpoint,
    write_history,
    write_json,
)
from aemrs.runs.genome import (
    GENOME_FORMAT,
    GENOME_LAYOUT,
    genome_config,
    genome_document,
    genome_settings,
    load_genome,
)
from aemrs.runs.run_dir import (
    RUN_FORMAT,
    RUN_VERSION,
    RunConfig,
    check_resume,
    check_start,
    read_config,
    read_run_config,
    room_keys,
    run_document,
    run_world,
)

__all__ = [
    "BEST",
    "CHECKPOINT",
    "CHECKPOINT_VERSION",
    "CONFIG",
    "GENOME_FORMAT",
    "GENOME_LAYOUT",
    "HISTORY",
    "HISTORY_FIELDS",
    "RUN_FORMAT",
    "RUN_VERSION",
    "TABLE_CSV",
    "TABLE_MD",
    "RunConfig",
    "append_history",
    "atomic_write_bytes",
    "atomic_write_text",
    "check_resume",
    "check_start",
    "genome_config",
    "genome_document",
    "genome_settings",
    "history_seconds",
    "load_checkpoint",
    "load_genome",
    "read_config",
    "read_history",
    "read_json",
    "read_run_config",
    "room_keys",
    "run_document",
    "run_world",
    "save_checkpoint",
    "write_history",
    "write_json",
]
