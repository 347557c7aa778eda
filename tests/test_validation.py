"""Validate, then act: a refused start writes nothing; resume checks the run's world."""

import hashlib
import json

import pytest

import aemrs
from aemrs import _core, runs
from aemrs.evolve.options import build_config
from aemrs.sim.errors import ConfigError
from aemrs.sim.rooms import bundled_spec, room_id
from aemrs.training.loop import TrainInterrupted, train
from clirun import SMALL_GA, invoke
from stops import StopAt

BASE = {
    "--population": "24", "--elites": "2", "--partners": "5", "--steps": "100",
    "--test-rooms": "1", "--test-trials": "2", "--generations": "2",
}  # fmt: skip


def train_args(out, **changes):
    options = BASE | {f"--{k.replace('_', '-')}": str(v) for k, v in changes.items()}
    return [
        "train",
        "--case",
        "2",
        "--quiet",
        "--out",
        out,
        *(x for kv in options.items() for x in kv),
    ]


def one_error(res):
    assert res.exit_code == 2, res.output
    assert "Traceback" not in res.output
    errors = [ln for ln in res.stderr.splitlines() if ln.startswith("Error:")]
    assert len(errors) == 1, res.stderr
    return errors[0]


def snapshot(folder):
    """Every file below ``folder`` (temp files included): path -> (bytes, mtime)."""
    return {
        p.relative_to(folder): (p.read_bytes(), p.stat().st_mtime_ns)
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def bad_size_room(tmp_path):
    path = tmp_path / "bad-size.toml"
    text = aemrs.Room.bundled(1).to_toml().replace("size = 2750.0", "size = -5.0")
    assert "size = -5.0" in text
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    ("bad", "message"),
    [
        ({"steps": 2_000_000_000}, "--steps"),
        ({"test_rooms": "1,missing-room.toml"}, "missing-room.toml"),
        ({"room": "missing-room.toml"}, "missing-room.toml"),
        ({"test_rooms": "1,{bad_size}"}, "size"),
        ({"room": "{bad_size}"}, "size"),
        ({"population": 3}, "population"),
        ({"elites": 30}, "elites"),
    ],
)
@pytest.mark.parametrize("existing", [False, True])
def test_a_refused_start_leaves_nothing_and_the_valid_command_then_works(
    tmp_path, bad, message, existing
):
    out = tmp_path / "D"
    if existing:
        out.mkdir()
    bad_size = bad_size_room(tmp_path)
    bad = {k: str(v).format(bad_size=bad_size) for k, v in bad.items()}
    if "room" in bad:  # --room replaces --case 2's room
        args = train_args(out, **bad)
        args.remove("--case")
        args.remove("2")
    else:
        args = train_args(out, **bad)
    assert message in one_error(invoke(*args))
    assert not out.exists() or not any(out.iterdir()), sorted(out.iterdir())
    res = invoke(*train_args(out))  # the same command with valid values
    assert res.exit_code == 0, res.output
    assert (out / runs.BEST).is_file()


def test_the_python_api_checks_before_it_writes(tmp_path):
    with pytest.raises(ConfigError, match=f"steps: expected an integer in 1..{_core.MAX_STEPS}"):
        build_config(case=2, steps=_core.MAX_STEPS + 1)
    build_config(case=2, steps=_core.MAX_STEPS)  # the limit itself is fine
    out = tmp_path / "D"
    config = build_config(
        case=2, generations=1, ga=SMALL_GA,
        steps=50, test_rooms=f"1,{bad_size_room(tmp_path)}", test_trials=1,
    )  # fmt: skip
    with pytest.raises(aemrs.RoomError, match="size"):
        train(config, out_dir=out)
    assert not out.exists()


# ------------------------------------------------------------------ resume checks the world


@pytest.fixture
def killed(tmp_path):
    """An interrupted run trained in and tested in a room file, plus a stray temp file."""
    room = tmp_path / "my-room.toml"
    room.write_text(aemrs.Room.bundled(2).to_toml())
    out = tmp_path / "run"
    config = build_config(
        schedule=f"1:2,{room}:2", ga=SMALL_GA,
        steps=80, test_rooms=f"3,{room}", test_trials=2, seed=7,
    )  # fmt: skip
    with pytest.raises(TrainInterrupted):
        train(config, out_dir=out, callbacks=[StopAt(2)])
    (out / ".history.csv.abc123.tmp").write_text("left by kill -9")
    return out, room.resolve(), config


def test_config_json_records_the_world(killed):
    out, room, _ = killed
    doc = json.loads((out / runs.CONFIG).read_text())
    assert doc["aemrs_version"] == aemrs.__version__
    assert doc["model_version"] == _core.MODEL_VERSION
    key = room_id(aemrs.Room.load(room))
    assert doc["rooms"] == {
        "train": {bundled_spec(1): room_id(aemrs.Room.bundled(1)), str(room): key},
        "test": {bundled_spec(3): room_id(aemrs.Room.bundled(3)), str(room): key},
    }
    # the documented key: the first 32 hex digits of `aemrs rooms show R --toml | sha256sum`
    for spec, recorded in (*doc["rooms"]["train"].items(), *doc["rooms"]["test"].items()):
        shown = invoke("rooms", "show", spec, "--toml")
        assert shown.exit_code == 0, shown.output
        assert recorded == hashlib.sha256(shown.stdout_bytes).hexdigest()[:32], spec


def test_resume_after_editing_a_room_exits_2_naming_it_and_touches_nothing(killed):
    out, room, _ = killed
    original = room.read_text()
    edited = original.replace("heading_deg = 0.0", "heading_deg = 90.0")  # start facing up
    assert edited != original
    room.write_text(edited)
    before = snapshot(out)
    error = one_error(invoke("train", "--resume", out, "--quiet"))
    assert str(room) in error and "training and test room" in error and "changed" in error
    assert snapshot(out) == before
    # the same check from Python; then, with the room restored, the run continues
    with pytest.raises(ConfigError, match="has changed since the run started"):
        train(None, out_dir=out, resume=True)
    assert snapshot(out) == before
    room.write_text(original)
    res = invoke("train", "--resume", out, "--quiet")
    assert res.exit_code == 0, res.output
    assert not list(out.glob(".*.tmp"))


def test_resume_with_a_room_file_gone_exits_2(killed):
    out, room, _ = killed
    room.unlink()
    before = snapshot(out)
    error = one_error(invoke("train", "--resume", out, "--quiet"))
    assert str(room) in error and "can no longer be loaded" in error
    assert snapshot(out) == before


def test_resume_of_another_model_version_exits_2_naming_both(killed):
    out, _, _ = killed
    doc = json.loads((out / runs.CONFIG).read_text())
    other = _core.MODEL_VERSION + 1
    runs.write_json(out / runs.CONFIG, doc | {"model_version": other})
    before = snapshot(out)
    error = one_error(invoke("train", "--resume", out, "--quiet"))
    assert f"model version {other}" in error and f"model version {_core.MODEL_VERSION}" in error
    assert snapshot(out) == before


@pytest.mark.parametrize("command", ["resume", "figures"])
def test_a_run_folder_of_an_older_format_is_refused_with_its_version(killed, command):
    out, _, _ = killed
    doc = json.loads((out / runs.CONFIG).read_text())
    assert doc["version"] == runs.RUN_VERSION == 3 and doc["strategy"] == "ga"
    for version in (1, 2):  # 2: no strategy named, CMA-ES runs in their own format
        old = {k: v for k, v in doc.items() if k not in ("model_version", "rooms", "strategy")}
        runs.write_json(out / runs.CONFIG, old | {"version": version, "aemrs_version": "0.0.9"})
        before = snapshot(out)
        args = {
            "resume": ("train", "--resume", out, "--quiet"),
            "figures": ("figures", out),
        }[command]
        error = one_error(invoke(*args))
        assert f"format version {version} (aemrs 0.0.9)" in error and "re-run it" in error, error
        assert snapshot(out) == before


def test_a_run_without_its_world_is_refused(killed):
    out, _, _ = killed
    doc = json.loads((out / runs.CONFIG).read_text())
    runs.write_json(out / runs.CONFIG, {k: v for k, v in doc.items() if k != "rooms"})
    error = one_error(invoke("train", "--resume", out, "--quiet"))
    assert "'model_version' and 'rooms'" in error and "re-run it" in error


def test_reproduce_does_not_reuse_a_run_of_another_world(tmp_path):
    args = ["reproduce", "--seeds", "1", "--fitness", "centre", "--population", "12",
            "--elites", "2", "--partners", "3", "--generations", "1", "--steps", "40",
            "--test-trials", "1", "--quiet", "--out", tmp_path]  # fmt: skip
    assert invoke(*args).exit_code == 0
    run_dir = tmp_path / "centre" / "case2-s0"
    doc = json.loads((run_dir / runs.CONFIG).read_text())
    runs.write_json(run_dir / runs.CONFIG, doc | {"model_version": _core.MODEL_VERSION - 1})
    before = snapshot(tmp_path)
    error = one_error(invoke(*args))
    assert str(run_dir) in error and f"model version {_core.MODEL_VERSION - 1}" in error
    assert snapshot(tmp_path) == before  # not even reproduce.json is rewritten
