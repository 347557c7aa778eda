"""``aemrs ensemble``: the acceptance rule, the plan, and a tiny ensemble run as a user runs it.

The tiny ensemble (2 room-1 variants, 3 sets, 2 test seeds, 4 screening seeds, a 20-robot
GA for 2 generations a room of 300-step episodes) runs once per module with the paper's
case-2 column as the targets; the tests read its files back and recompute what they claim.
"""

import json
import os
from pathlib import Path

import numpy as np
import pytest

from aemrs import runs
from aemrs.cli import ensemble_command
from aemrs.evolve.config import TrainConfig
from aemrs.experiments.ensemble_plan import (
    PAPER_CASE2,
    ROOM_SEED_STRIDE,
    EnsembleSpec,
    accepts,
    band,
    room_seed,
)
from aemrs.scoring.trials import test_genome
from aemrs.sim.errors import ConfigError
from aemrs.sim.generate import generate_room
from aemrs.training.loop import train
from clirun import fails, ok, options

ROOT = Path(__file__).resolve().parent.parent
DEPARTURE = "Two seeds per set, not ten (a test)."
TINY = [
    "--variants", "2", "--max-variants", "8", "--sets", "3", "--seeds", "2",
    "--first-seed", "2000", "--screen-seeds", "4", "--screen-first-seed", "1000",
    "--coverage", "0.99", "--max-candidates", "200", "--design", "paper-text",
    *options(population=20, elites=2, partners=4, generations=2, steps=300, test_trials=3,
            mutation_rate=0.01),
]  # fmt: skip


def test_band_is_the_central_share_and_a_target_on_its_edge_is_accepted():
    scores = list(range(0, 101))  # quantiles of 0..100 are the share itself
    assert band(scores, 0.9) == pytest.approx((5.0, 95.0))
    assert accepts(scores, 5.0, 0.9) and accepts(scores, 95.0, 0.9)
    assert not accepts(scores, 4.9, 0.9) and not accepts(scores, 95.1, 0.9)
    assert PAPER_CASE2 == (71.0, 65.0, 66.0, 71.0, 68.0, 29.0)


def test_spec_refuses_test_seeds_that_screen_and_wrong_targets():
    with pytest.raises(ConfigError, match="fresh"):
        EnsembleSpec(screen_seeds=(1, 2, 3), seeds=(3, 4))
    with pytest.raises(ConfigError, match="targets"):
        EnsembleSpec(targets=(71.0,))
    with pytest.raises(ConfigError, match="max_variants"):
        EnsembleSpec(variants=3, max_variants=2)
    assert [EnsembleSpec(sets=11, variants=3).sets_of(i) for i in range(3)] == [4, 4, 3]


def test_each_variant_screens_its_own_candidates():
    seeds = {room_seed(v, i) for v in range(1, 13) for i in range(400)}
    assert len(seeds) == 12 * 400
    assert room_seed(2, 0) == 2 * ROOM_SEED_STRIDE


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """The tiny ensemble, run once through the CLI: (out folder, doc, result output)."""
    base = tmp_path_factory.mktemp("ensemble")
    out, doc = base / "runs", base / "docs" / "ensemble.md"
    here = os.getcwd()
    os.chdir(base)  # regression: a relative --out (the default's form) once broke the screening
    try:
        result = ok(
            "ensemble", *TINY, "--out", "runs", "--doc", doc, "--figures", "docs/img",
            "--preregistration", ROOT / "docs" / "preregistration.md", "--jobs", "2",
            "--threads", "2", "--executor", "local", "--departure", DEPARTURE,
        )  # fmt: skip
    finally:
        os.chdir(here)
    return out, doc, result


def test_ensemble_writes_its_report_figures_manifest_and_record(tiny):
    out, doc, result = tiny
    assert "case 1 - case 2 over 3 sets" in result.output
    text = doc.read_text()
    assert "# The claim across rooms" in text and "3 room sets" in text
    assert f"## Departures from the pre-registration\n\n- {DEPARTURE}\n" in text
    for png in ("forest.png", "distributions.png"):
        assert (doc.parent / "img" / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    record = json.loads((out / "ensemble.json").read_text())
    assert len(record["sets"]) == 3 and len(record["scores"]) == 3
    manifest = json.loads(doc.with_name("ensemble-manifest.json").read_text())
    roles = [r["role"] for r in manifest["runs"]]
    assert roles.count("case1") == 3 * 2 and roles.count("prefix") == 2 * 2
    assert roles.count("case2") == 2 * 2
    assert all(r["start"] and r["end"] for r in manifest["runs"])


def test_every_set_is_rebuilt_from_its_design_slot_and_seed(tiny):
    out, _, _ = tiny
    record = json.loads((out / "ensemble.json").read_text())
    for s in record["sets"]:
        assert [r["slot"] for r in s["rooms"]] == [1, 2, 3, 4, 5, 6]
        for r in s["rooms"]:
            room = generate_room(r["design"], r["slot"], r["seed"])
            assert room.key == r["key"]
            assert (out / "rooms" / f"{r['key']}.toml").read_text() == room.toml


def test_acceptance_is_rejection_sampling_in_draw_order(tiny):
    out, _, _ = tiny
    record = json.loads((out / "ensemble.json").read_text())
    accepted = [v for v in record["variants"] if v["accepted"]]
    assert [v["seed"] for v in record["variants"]] == list(range(1, len(record["variants"]) + 1))
    assert len(accepted) == 2 and record["variants"][-1]["accepted"]
    for v in record["variants"]:
        lo, hi = v["band"]
        assert v["accepted"] == (lo <= PAPER_CASE2[0] <= hi)
        for c in v["candidates"]:
            assert c["accepted"] == (c["low"] <= PAPER_CASE2[c["slot"] - 1] <= c["high"])
            assert c["seed"] // ROOM_SEED_STRIDE == v["seed"]
        for slot in range(2, 7):
            drawn = [c for c in v["candidates"] if c["slot"] == slot]
            assert [c["seed"] % ROOM_SEED_STRIDE for c in drawn] == list(range(len(drawn)))
            if drawn:
                assert drawn[-1]["accepted"]  # drawing stops at the last one needed
    for s in record["sets"]:
        variant = next(v for v in record["variants"] if v["seed"] == s["variant"])
        keys = {c["key"] for c in variant["candidates"] if c["accepted"]}
        assert {r["key"] for r in s["rooms"][1:]} <= keys


def test_case1_from_its_prefix_equals_the_run_from_scratch(tiny, tmp_path):
    out, _, _ = tiny
    run = next((out / "sets").iterdir()) / "case1-s2000"
    config = runs.read_run_config(run)
    assert isinstance(config, TrainConfig) and len(config.schedule) == 3
    train(config, out_dir=tmp_path / "scratch")
    assert (tmp_path / "scratch" / runs.BEST).read_text() == (run / runs.BEST).read_text()
    assert (tmp_path / "scratch" / runs.TABLE_CSV).read_text() == (run / runs.TABLE_CSV).read_text()


def test_case2_scores_are_its_robot_tested_in_the_sets_rooms(tiny):
    out, _, _ = tiny
    record = json.loads((out / "ensemble.json").read_text())
    s, scores = record["sets"][0], record["scores"][0]
    specs = [str(out / "rooms" / f"{r['key']}.toml") for r in s["rooms"]]
    for i, seed in enumerate(scores["seeds"]):
        run = out / "fresh" / f"room1-{s['variant']}" / f"case2-s{seed}"
        genome, _ = runs.load_genome(run / runs.BEST)
        config = runs.read_run_config(run)
        tests = test_genome(genome, specs, trials=config.test_trials, seed=seed,
                            **config.episode_kwargs)  # fmt: skip
        assert np.array([t.mean_pct for t in tests]) == pytest.approx(scores["case2"][i], abs=1e-9)


def test_running_it_again_trains_nothing_and_writes_the_same_report(tiny):
    out, doc, _ = tiny
    before = doc.read_text()
    stamps = {p: p.stat().st_mtime_ns for p in out.rglob(runs.BEST)}
    here = os.getcwd()
    os.chdir(out.parent)
    try:  # the same command line (the report quotes it), with --quiet
        ok(
            "ensemble", *TINY, "--out", "runs", "--doc", doc, "--figures", "docs/img",
            "--preregistration", ROOT / "docs" / "preregistration.md", "--quiet",
            "--departure", DEPARTURE,
        )  # fmt: skip
    finally:
        os.chdir(here)
    assert {p: p.stat().st_mtime_ns for p in out.rglob(runs.BEST)} == stamps
    assert doc.read_text() == before


def test_ensemble_user_errors_exit_2(tmp_path):
    fails("ensemble", "--seeds", "1", message="--seeds")
    fails("ensemble", "--ray-address", "auto", message="--ray-address needs --executor ray")
    fails(
        "ensemble", "--first-seed", "1000", "--screen-first-seed", "1000",
        "--out", tmp_path / "r", "--doc", tmp_path / "d.md", "--figures", tmp_path / "img",
        message="fresh",
    )  # fmt: skip
    fails("ensemble", "--preregistration", tmp_path / "none.md", "--out", tmp_path / "r",
          message="--preregistration")  # fmt: skip
    fails(
        "ensemble", "--variants", "2", "--max-variants", "1", "--out", tmp_path / "r",
        "--doc", tmp_path / "d.md", "--figures", tmp_path / "img",
        message="max_variants",
    )  # fmt: skip
    assert not (tmp_path / "d.md").exists()
    assert ensemble_command.name == "ensemble"


def test_ray_gives_the_same_ensemble_as_local(tiny, tmp_path, monkeypatch):
    pytest.importorskip("ray")
    monkeypatch.setenv("RAY_USAGE_STATS_ENABLED", "0")
    out, doc, _ = tiny
    monkeypatch.chdir(tmp_path)
    ok(
        "ensemble", *TINY, "--out", "runs", "--doc", doc.parent / "ray.md", "--figures",
        "docs/img", "--preregistration", ROOT / "docs" / "preregistration.md", "--quiet",
        "--executor", "ray", "--departure", DEPARTURE,
    )  # fmt: skip
    got = json.loads((tmp_path / "runs" / "ensemble.json").read_text())
    assert got == json.loads((out / "ensemble.json").read_text())
    for best in out.rglob(runs.BEST):  # the same genomes (their configs name other folders)
        mine, theirs = (
            json.loads(p.read_text()) for p in (best, tmp_path / "runs" / best.relative_to(out))
        )
        assert (mine["genome"], mine["fitness"]) == (theirs["genome"], theirs["fitness"]), best
