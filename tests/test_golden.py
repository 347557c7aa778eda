"""Golden values: the paper's two runs at seed 0, pinned bit for bit.

Seeding and the GA's draw order are otherwise only compared with themselves; a change that
moves any published number fails here. The reading, noise model and room set are given
explicitly, so a change of their defaults does not move these values (when the default set
became ``paper``, only the room labels of ``history.csv`` and ``table.csv`` changed, to
``Room N (structured)``, and with them those two digests; genome, fitness and Table 1 are
as before). A change that is meant to move them (and raises ``MODEL_VERSION`` where the
simulator changes) updates the values below, computed with ``aemrs train --case C --seed 0
--fitness footprint --noise-model multiplicative --set structured`` (the other settings at
their defaults) and the digests of ``digests()``.
"""

import csv
import hashlib
import json

import numpy as np
import pytest

from aemrs import runs
from clirun import ok

SETTINGS = ["--seed", "0", "--fitness", "footprint", "--noise-model", "multiplicative",
            "--set", "structured"]  # fmt: skip

GOLDEN = {
    1: {
        "generations": 180,
        "history": "5ab381daf1e6ba918df10b6745fd91fecf10db9dbb6b7ae32dfa4997c172f479",
        "table_csv": "40d916c543f1fdd533cf9a8dc68902eaa4664f89bc4fdd850c72658d5cc7961b",
        "genome": "de2b3028dfac48100cfd1466eb8617c6771b2463cee2d7bb06b565d8c2699675",
        "fitness": 0.4558216350123865,
        "table": {
            "Room 1 (structured)": 22.608340147179064, "Room 2 (structured)": 12.572373862696445,
            "Room 3 (structured)": 43.629232039636655, "Room 4 (structured)": 17.78786628146925,
            "Room 5 (structured)": 20.479933802234175, "Room 6 (structured)": 1.7177914110429453,
        },
    },
    2: {
        "generations": 180,
        "history": "664c44c25745259b5c65695deca875457f3fa9b40c1f3785629c607c34e56cac",
        "table_csv": "0bc1c59dec5970597b187bff5c1599921fbb50f388291c1ca0cea87a83ad4e77",
        "genome": "b0b432da490be40179c0dd499d03cd0d9b9ad63d6acf95a12e5483073ad85787",
        "fitness": 0.5482420278004906,
        "table": {
            "Room 1 (structured)": 54.570727718724456, "Room 2 (structured)": 12.034739454094295,
            "Room 3 (structured)": 32.658959537572244, "Room 4 (structured)": 6.099876186545604,
            "Room 5 (structured)": 17.517583781547373, "Room 6 (structured)": 1.7177914110429453,
        },
    },
}  # fmt: skip


def digests(run_dir) -> dict:
    """What the test pins of a run directory (history.csv's wall times and elite means left out)."""
    rows = list(csv.reader((run_dir / runs.HISTORY).open(newline="")))
    drop = {rows[0].index("seconds"), rows[0].index("elite_mean")}  # elite_mean: test_train.py
    history = "".join(",".join(v for i, v in enumerate(r) if i not in drop) + "\n" for r in rows)
    doc = json.loads((run_dir / runs.BEST).read_text())
    table = list(csv.DictReader((run_dir / runs.TABLE_CSV).open(newline="")))
    return {
        "generations": len(rows) - 1,
        "history": hashlib.sha256(history.encode()).hexdigest(),
        "table_csv": hashlib.sha256((run_dir / runs.TABLE_CSV).read_bytes()).hexdigest(),
        "genome": hashlib.sha256(np.asarray(doc["genome"], dtype="<f8").tobytes()).hexdigest(),
        "fitness": doc["fitness"],
        "table": {r["room"]: float(r["mean_pct"]) for r in table},
    }


@pytest.mark.parametrize("case", [1, 2])
def test_the_papers_runs_at_seed_0_give_the_pinned_values(case, tmp_path):
    ok("train", "--case", case, *SETTINGS, "--quiet", "--out", tmp_path)
    got, want = digests(tmp_path), GOLDEN[case]
    assert got["table"] == want["table"]  # Table 1, the published numbers, first
    assert got == want
