"""Training configuration: presets, schedules, validation, JSON round trip."""

import dataclasses
import json

import pytest

from aemrs.evolve.config import GAConfig, Stage, TrainConfig, parse_schedule, preset
from aemrs.evolve.options import build_config
from aemrs.scoring.paper import PAPER_TABLE, paper_pct
from aemrs.sim.errors import ConfigError
from aemrs.sim.rooms import DEFAULT_ROOM_SET, ROOM_SETS, bundled_spec, parse_rooms, room_label


def b(n: int) -> str:
    """Room n of the default set, as configs spell it."""
    return bundled_spec(n)


def test_presets_are_the_papers_cases():
    c1 = preset("case1", seed=3)
    assert [(s.room, s.generations) for s in c1.schedule] == [(b(1), 60), (b(2), 60), (b(3), 60)]
    assert c1.case == 1 and c1.seed == 3 and c1.generations == 180
    c2 = preset("case 2")
    assert [(s.room, s.generations) for s in c2.schedule] == [(b(1), 180)]
    assert c2.case == 2
    ga = c1.ga
    assert (ga.population, ga.elites, ga.partners, ga.mutation_rate) == (200, 10, 10, 0.01)
    assert (ga.crossover, ga.scheme, c1.select, c1.trials) == ("uniform", "paper", "last", 1)
    assert c1.test_rooms == tuple(b(n) for n in range(1, 7)) and c1.test_trials == 10
    assert PAPER_TABLE[1][2] == 82.5 and PAPER_TABLE[2][6] == 29.0
    with pytest.raises(ConfigError, match="case1 or case2"):
        preset("case3")


def test_config_is_frozen_and_keyword_only():
    cfg = preset("case2")
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.seed = 1
    with pytest.raises(TypeError):
        TrainConfig((Stage(room="1", generations=1),))


def test_stage_lookup():
    cfg = preset("case1")
    assert [cfg.stage_of(g) for g in (0, 59, 60, 119, 120, 179)] == [0, 0, 1, 1, 2, 2]
    assert cfg.stage_start(2) == 120
    with pytest.raises(IndexError):
        cfg.stage_of(180)


def test_parse_schedule_numbers_and_files(tmp_path):
    room = tmp_path / "my:room.toml"  # a colon in the name: the last one splits
    room.write_text("x")
    stages = parse_schedule(f"4:60, 5:30,{room}:7")
    assert [(s.room, s.generations) for s in stages] == [(b(4), 60), (b(5), 30), (str(room), 7)]
    assert stages[0].label == "Room 4" and stages[2].label == "my:room.toml"
    assert room_label("6") == "Room 6"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("4", "expected ROOM:GENERATIONS"),
        ("4:x", "expected ROOM:GENERATIONS"),
        ("4:0", "generations must be >= 1"),
        ("7:10", "bundled rooms are 1..6"),
        ("nofile.toml:10", "neither a bundled room number"),
        (":10", "empty room"),
        ("1:10,,2:5", "schedule entry 2"),
    ],
)
def test_parse_schedule_errors(text, message):
    with pytest.raises(ConfigError, match=message):
        parse_schedule(text)


def test_parse_rooms():
    assert parse_rooms("1, 3,6") == (b(1), b(3), b(6))
    with pytest.raises(ConfigError, match="--rooms"):
        parse_rooms("0", where="--rooms")


def test_build_config_choices():
    assert build_config().case == 1  # default: the paper's case 1
    c = build_config(case=1, generations=5, ga={"population": 40, "elites": 3}, seed=4)
    assert [s.generations for s in c.schedule] == [5, 5, 5] and c.ga.population == 40
    assert build_config(case=2).schedule == (Stage(room=b(1), generations=180),)
    c = build_config(room="4", generations=9)
    assert c.schedule == (Stage(room=b(4), generations=9),) and c.case is None
    assert build_config(case=2, room="1").case == 2
    c = build_config(schedule="4:60,5:60", test_rooms="1,2")
    assert c.case is None and c.generations == 120 and c.test_rooms == (b(1), b(2))


def test_room_sets_are_named_set_colon_number_wherever_a_room_is_taken():
    assert set(ROOM_SETS) == {"structured", "paper"} and DEFAULT_ROOM_SET in ROOM_SETS
    other = next(s for s in ROOM_SETS if s != DEFAULT_ROOM_SET)
    # a plain number is the default set's room; SET:N names any set's
    assert parse_rooms(f"2,{other}:5") == (f"{DEFAULT_ROOM_SET}:2", f"{other}:5")
    stages = parse_schedule(f"{other}:1:60,3:5")
    assert [(s.room, s.generations) for s in stages] == [(f"{other}:1", 60), (b(3), 5)]
    assert room_label(b(3)) == "Room 3" and room_label(f"{other}:3") == f"Room 3 ({other})"
    # a preset and build_config in another set: the case's rooms and the test rooms
    c1 = preset("case1", room_set=other)
    assert [s.room for s in c1.schedule] == [f"{other}:{n}" for n in (1, 2, 3)]
    assert c1.test_rooms == tuple(f"{other}:{n}" for n in range(1, 7))
    c2 = build_config(case=2, room_set=other)
    assert c2.schedule[0].room == f"{other}:1" and c2.case == 2
    assert build_config(room="4", room_set=other).schedule[0].room == f"{other}:4"
    with pytest.raises(ConfigError, match="--set: expected one of"):
        build_config(room_set="nope")
    with pytest.raises(ConfigError, match="bundled rooms are"):
        parse_rooms(f"{other}:7")
    with pytest.raises(ConfigError, match="neither a bundled room"):
        parse_rooms("nope:3")
    # the paper's value of room N is that of every set's room N
    assert paper_pct(1, f"{other}:2") == paper_pct(1, b(2)) == 82.5


def test_a_saved_config_round_trips():
    cfg = preset("case1", room_set="paper")
    assert TrainConfig.from_dict(cfg.to_dict()) == cfg


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"schedule": "1:5", "case": 1}, "--schedule replaces"),
        ({"schedule": "1:5", "generations": 3}, "--generations cannot"),
        ({"case": 1, "room": "2"}, "case 1 trains in rooms 1, 2, 3"),
        ({"case": 3}, "--case"),
        ({"generations": 0}, "--generations"),
        ({"room": "9"}, "--room"),
        ({"trials": 0}, "--trials: expected"),
        ({"select": "first"}, "--select: expected"),
        ({"seed": -1}, "seed"),
        ({"steps": 0}, "--steps: expected"),
        ({"test_trials": 0}, "--test-trials: expected"),
        ({"ga": {"population": 50}}, "population"),
    ],
)
def test_build_config_errors(kwargs, message):
    with pytest.raises(ConfigError, match=message):
        build_config(**kwargs)


def test_dict_round_trip_through_json():
    cfg = build_config(
        schedule="2:3,5:4",
        ga={"population": 30, "elites": 3, "partners": 4, "crossover": "one-point"},
        seed=2**63 + 5,
        trials=2,
        select="best-ever",
        noise=False,
    )
    back = TrainConfig.from_dict(json.loads(json.dumps(cfg.to_dict())))
    assert back == cfg


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"colour": 1}, "unknown field 'colour'"),
        ({"schedule": "1:5"}, "schedule"),
        ({"schedule": [{"room": "1"}]}, "malformed"),
        ({"ga": {"population": 1}}, "population"),
        ({"ga": {"size": 1}}, "ga: unknown field 'size'"),
        ({"ga": [200]}, "ga: expected a JSON object"),
        ({"test_rooms": "1"}, "test_rooms"),
        ({"noise": 1}, "noise"),
    ],
)
def test_from_dict_errors(change, message):
    d = preset("case2").to_dict() | change
    with pytest.raises(ConfigError, match=message):
        TrainConfig.from_dict(d)


def test_gaconfig_defaults_match_paper():
    assert GAConfig() == GAConfig(population=200, elites=10, partners=10, mutation_rate=0.01)


def test_load_rooms_prepares_bundled_rooms_side_by_side_and_raises_the_first_bad_one(
    monkeypatch: pytest.MonkeyPatch, tmp_path
) -> None:
    """The bundled rooms of a list are prepared on a thread per core, each once and the same
    room as one loaded alone; a bad spec still raises, the first one in order."""
    from aemrs import _core
    from aemrs.sim import rooms

    monkeypatch.setattr(rooms, "_BUNDLED", {})
    monkeypatch.setattr(rooms.os, "cpu_count", lambda: 2)
    made: list[tuple[int, str | None]] = []
    real = _core.Room.bundled

    def counted(n: int, room_set: str | None = None) -> _core.Room:
        made.append((n, room_set))
        return real(n, room_set)

    monkeypatch.setattr(rooms._core.Room, "bundled", counted)
    specs = ["paper:1", "structured:2", "paper:1", "paper:3"]
    got = rooms.load_rooms(specs)
    assert list(got) == ["paper:1", "structured:2", "paper:3"]
    assert sorted(made) == [(1, "paper"), (2, "structured"), (3, "paper")]  # each once
    assert got["structured:2"] is rooms.load_room("structured:2")  # kept, not made again
    assert got["paper:3"].max_zones == real(3, "paper").max_zones
    missing = tmp_path / "missing.toml"
    with pytest.raises(ConfigError, match="room paper:9"):
        rooms.load_rooms(["paper:2", "paper:9", str(missing)])
