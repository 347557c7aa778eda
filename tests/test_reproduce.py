"""``reproduce``: the statistics and a tiny end-to-end comparison."""

import csv
import json
import math

import numpy as np
import pytest

import aemrs
from aemrs import reproduce as rp
from aemrs import seeding


@pytest.mark.parametrize(
    ("df", "value"),
    [(1, 12.706204736), (4, 2.776445105), (9, 2.262157163), (30, 2.042272456), (1000, 1.962339)],
)
def test_t_quantile_matches_tables(df, value):
    assert rp.t_quantile(0.975, df) == pytest.approx(value, rel=1e-6)


def test_paired_t_test_known_values():
    # differences 0.5, 0.1, 1.0, -0.2, 0.5: mean 0.38, sd 0.4550..., t = 1.8676, df 4
    t, one, two = rp.paired_t_test([1, 2, 3, 4, 5.5], [0.5, 1.9, 2, 4.2, 5])
    assert t == pytest.approx(1.8676, abs=1e-4)
    assert two == pytest.approx(0.13521, abs=1e-4)  # R: t.test(paired=TRUE)
    assert one == pytest.approx(two / 2)
    t2, one2, two2 = rp.paired_t_test([0.5, 1.9, 2, 4.2, 5], [1, 2, 3, 4, 5.5])
    assert (t2, two2) == pytest.approx((-t, two)) and one2 == pytest.approx(1 - two / 2)


def test_paired_t_test_edge_cases():
    assert all(math.isnan(x) for x in rp.paired_t_test([1.0], [0.0]))
    assert rp.paired_t_test([2, 3], [1, 2]) == (math.inf, 0.0, 0.0)
    assert rp.paired_t_test([1, 2], [1, 2]) == (0.0, 0.5, 1.0)


def test_betainc_against_closed_forms():
    # I_x(1, 1) = x; I_x(a, 1) = x**a; I_x(1, b) = 1 - (1 - x)**b
    for x in (0.01, 0.3, 0.5, 0.9):
        assert rp._betainc(1, 1, x) == pytest.approx(x)
        assert rp._betainc(3.5, 1, x) == pytest.approx(x**3.5)
        assert rp._betainc(1, 2.5, x) == pytest.approx(1 - (1 - x) ** 2.5)


def test_reproduce_small(tmp_path):
    seen = []

    def callbacks(case, seed):
        seen.append((case, seed))
        return ()

    result = rp.reproduce(
        [3, 5],
        out_dir=tmp_path,
        ga={"population": 24, "elites": 2, "partners": 5},
        generations=1,
        steps=80,
        test_trials=2,
        callbacks=callbacks,
    )
    assert seen == [(1, 3), (2, 3), (1, 5), (2, 5)]
    assert result.seeds == (3, 5) and len(result.rooms) == 6
    assert set(result.scores) == {"case1", "case2", *aemrs.BASELINES}
    for name, per_room in result.scores.items():
        for label, values in per_room.items():
            assert len(values) == 2 and all(0 <= v <= 100 for v in values), (name, label)
    # the case scores are the runs' own tables
    run = aemrs.train(None, out_dir=tmp_path / "case1-s5", resume=True)
    assert result.scores["case1"]["Room 4"][1] == run.tests[3].mean_pct
    # baselines follow the seeding contract
    room = aemrs.Room.bundled(2)
    b = aemrs.BASELINES.index("bouncer")
    s = seeding.derive(3, seeding.BASELINE, b, 1)
    fits = [
        aemrs.rollout_baseline("bouncer", room, steps=80, seed=s, index=j).fitness for j in range(2)
    ]
    assert result.scores["bouncer"]["Room 2"][0] == pytest.approx(100 * np.mean(fits))
    _, one, two = result.tests["average"]
    assert 0 <= one <= 1 and 0 <= two <= 1
    assert "± " in result.table and "paper case 1" in result.table
    rows = list(csv.DictReader((tmp_path / "reproduce.csv").open()))
    assert len(rows) == (2 + len(aemrs.BASELINES)) * 6 * 2
    assert (tmp_path / "reproduce.md").read_text() == result.table
    settings = json.loads((tmp_path / "reproduce.json").read_text())
    assert settings["seeds"] == [3, 5] and settings["aemrs_version"] == aemrs.__version__
    assert settings["case1"]["case"] == 1 and settings["case2"]["case"] == 2
    assert settings["case1"]["ga"]["population"] == settings["case2"]["ga"]["population"]
