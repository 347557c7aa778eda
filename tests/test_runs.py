"""Run-dir helpers: atomic writes, checkpoints without pickle, genome files."""

import json
import os

import numpy as np
import pytest

import aemrs
from aemrs import runs


def test_atomic_write_replaces_whole_file_with_normal_mode(tmp_path):
    path = tmp_path / "f.txt"
    runs.atomic_write_text(path, "old")
    runs.atomic_write_text(path, "new")
    assert path.read_text() == "new"
    (tmp_path / "plain.txt").write_text("x")
    assert os.stat(path).st_mode == os.stat(tmp_path / "plain.txt").st_mode
    assert not list(tmp_path.glob(".*.tmp"))


def test_failed_write_keeps_old_file_and_no_temp(tmp_path, monkeypatch):
    path = tmp_path / "f.json"
    runs.write_json(path, {"a": 1})

    def boom(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(OSError, match="disk full"):
        runs.write_json(path, {"a": 2})
    assert json.loads(path.read_text()) == {"a": 1}
    assert not list(tmp_path.glob(".*.tmp"))


def test_checkpoint_round_trip_is_exact_and_pickle_free(tmp_path):
    path = tmp_path / "c.npz"
    pop = np.random.default_rng(0).uniform(-1, 1, (5, 57))
    state = {"next_generation": 3, "history": [{"best": 0.1 + 0.2}], "x": [1.5e-300]}
    runs.save_checkpoint(path, state, {"population": pop})
    back, arrays = runs.load_checkpoint(path)
    assert back["history"][0]["best"] == 0.1 + 0.2 and back["x"] == [1.5e-300]
    np.testing.assert_array_equal(arrays["population"], pop)
    with np.load(path, allow_pickle=False) as npz:  # readable without pickle
        assert set(npz.files) == {"state", "population"}
    path.write_bytes(b"PK\x03\x04 broken")
    with pytest.raises(aemrs.AemrsError, match="not a valid aemrs checkpoint"):
        runs.load_checkpoint(path)


def test_history_csv_round_trip(tmp_path):
    rows = [
        {"generation": 0, "room": "Room 1", "best": 1 / 3, "elite_mean": 0.3, "mean": 0.1,
         "worst": 0.0, "best_so_far": 1 / 3, "seconds": 0.25},
        {"generation": 1, "room": "my, room.toml", "best": 0.5, "elite_mean": 0.4, "mean": 0.2,
         "worst": 0.01, "best_so_far": 0.5, "seconds": 0.5},
    ]  # fmt: skip
    runs.write_history(tmp_path / "h.csv", rows)
    assert runs.read_history(tmp_path / "h.csv") == rows


def _genome_file(tmp_path, **change):
    doc = runs.genome_document(
        np.linspace(-1, 1, 57), fitness=0.5, generation=7, seed=3, config={"steps": 100}
    )
    doc.update(change)
    path = tmp_path / "best.json"
    path.write_text(json.dumps(doc))
    return path


def test_load_genome(tmp_path):
    genome, doc = runs.load_genome(_genome_file(tmp_path))
    np.testing.assert_array_equal(genome, np.linspace(-1, 1, 57))
    assert doc["layout"] == runs.GENOME_LAYOUT and doc["aemrs_version"] == aemrs.__version__


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"format": "other"}, "field 'format'"),
        ({"version": 2}, "field 'version'"),
        ({"genome": "abc"}, "field 'genome': expected a list of 57 numbers, got str"),
        ({"genome": [0.0] * 56}, "got 56 items"),
        ({"genome": [0.0] * 56 + ["x"]}, "item 56: expected a finite number"),
        ({"genome": [0.0] * 56 + [True]}, "item 56"),
    ],
)
def test_load_genome_errors_name_file_and_field(tmp_path, change, message):
    path = _genome_file(tmp_path, **change)
    with pytest.raises(aemrs.GenomeError, match=message) as info:
        runs.load_genome(path)
    assert str(path) in str(info.value)


def test_load_genome_not_json(tmp_path):
    path = tmp_path / "x.json"
    path.write_text("[1, 2")
    with pytest.raises(aemrs.GenomeError, match=r"x\.json: not valid JSON"):
        runs.load_genome(path)
    path.write_text("[1, 2]")
    with pytest.raises(aemrs.GenomeError, match="expected a JSON object"):
        runs.load_genome(path)
