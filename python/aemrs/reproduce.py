"""``aemrs reproduce``: the paper's Table 1 across seeds, with baselines and a paired test.

For each seed ``s`` it runs case 1 and case 2 (run dirs ``case1-s{s}``, ``case2-s{s}``
under the output folder, resumed when they exist), and scores the scripted baselines
(``aemrs.BASELINES``) in the same test rooms with the same trials. A controller's score in a
room for one seed is the mean of its test trials; the table gives, per room, the mean
across seeds ± the half-width of the 95% Student-t confidence interval. Case 1 versus case 2
is a paired t-test across seeds (per room and on the six-room average), one-sided
(H1: case 1 explores more) and two-sided p-values.
"""

from __future__ import annotations

import io
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from aemrs import _core, runs
from aemrs.config import PAPER_TABLE, ConfigError, TrainConfig, build_config, room_label
from aemrs.evaluation import test_baseline
from aemrs.train import TrainResult, read_run_config, train

__all__ = ["ReproduceResult", "paired_t_test", "reproduce", "t_quantile"]


def _betacf(a: float, b: float, x: float) -> float:
    tiny, eps = 1e-300, 3e-16
    qab, qap, qam = a + b, a + 1.0, a - 1.0
    c, d = 1.0, 1.0 - qab * x / qap
    d = 1.0 / (d if abs(d) > tiny else tiny)
    h = d
    for m in range(1, 500):
        m2 = 2 * m
        for aa in (
            m * (b - m) * x / ((qam + m2) * (a + m2)),
            -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2)),
        ):
            d = 1.0 + aa * d
            d = 1.0 / (d if abs(d) > tiny else tiny)
            c = 1.0 + aa / c
            c = c if abs(c) > tiny else tiny
            h *= d * c
        if abs(d * c - 1.0) < eps:
            break
    return h


def _betainc(a: float, b: float, x: float) -> float:
    """Compute the regularized incomplete beta function I_x(a, b)."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    ln = math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b)
    front = math.exp(ln + a * math.log(x) + b * math.log1p(-x))
    if x < (a + 1.0) / (a + b + 2.0):
        return front * _betacf(a, b, x) / a
    return 1.0 - front * _betacf(b, a, 1.0 - x) / b


def _t_two_sided(t: float, df: int) -> float:
    """P(|T| >= |t|) for Student's t with ``df`` degrees of freedom."""
    return _betainc(df / 2.0, 0.5, df / (df + t * t))


def t_quantile(q: float, df: int) -> float:
    """Return the ``q`` quantile (0.5 < q < 1) of Student's t with ``df`` degrees of freedom."""
    lo, hi = 0.0, 1e7
    target = 2.0 * (1.0 - q)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if _t_two_sided(mid, df) > target:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def paired_t_test(a: Sequence[float], b: Sequence[float]) -> tuple[float, float, float]:
    """Paired t-test of ``a`` against ``b``: (t, one-sided p for a > b, two-sided p).

    With fewer than two pairs the p-values are NaN.
    """
    d = np.asarray(a, dtype=np.float64) - np.asarray(b, dtype=np.float64)
    n = d.size
    if n < 2:
        return math.nan, math.nan, math.nan
    mean, sd = float(d.mean()), float(d.std(ddof=1))
    if sd == 0.0:
        if mean == 0.0:
            return 0.0, 0.5, 1.0
        return math.copysign(math.inf, mean), (0.0 if mean > 0 else 1.0), 0.0
    t = mean / (sd / math.sqrt(n))
    two = _t_two_sided(t, n - 1)
    one = two / 2.0 if t > 0 else 1.0 - two / 2.0
    return t, one, two


def _ci(values: Sequence[float]) -> tuple[float, float]:
    v = np.asarray(values, dtype=np.float64)
    if v.size < 2:
        return float(v.mean()), math.nan
    half = t_quantile(0.975, v.size - 1) * float(v.std(ddof=1)) / math.sqrt(v.size)
    return float(v.mean()), half


@dataclass(frozen=True, kw_only=True)
class ReproduceResult:
    """Per-seed scores (exploration %, ``scores[controller][room][seed]``) and the tests.

    Controllers are ``"case1"``, ``"case2"`` and the baselines' names; rooms are labels.
    """

    seeds: tuple[int, ...]
    rooms: tuple[str, ...]
    scores: dict[str, dict[str, list[float]]]
    tests: dict[str, tuple[float, float, float]]
    """Room label or ``"average"`` -> (t, one-sided p case 1 > case 2, two-sided p)."""
    table: str
    out_dir: Path | None


def _run_case(
    case: int,
    seed: int,
    out: Path,
    make: Callable[[int, int], TrainConfig],
    callbacks: Callable[[int, int], Sequence[Any]],
    threads: int | None,
) -> TrainResult:
    run_dir = out / f"case{case}-s{seed}"
    config = make(case, seed)
    cbs = callbacks(case, seed)
    if (run_dir / runs.CONFIG).exists():
        if read_run_config(run_dir) != config:
            raise ConfigError(
                f"{run_dir}: holds a run with other settings; use another --out or remove it"
            )
        return train(None, out_dir=run_dir, resume=True, callbacks=cbs, threads=threads)
    return train(config, out_dir=run_dir, callbacks=cbs, threads=threads)


def reproduce(
    seeds: Sequence[int],
    *,
    out_dir: str | Path,
    ga: Mapping[str, Any] | None = None,
    generations: int | None = None,
    callbacks: Callable[[int, int], Sequence[Any]] = lambda case, seed: (),
    threads: int | None = None,
    **fields: Any,
) -> ReproduceResult:
    """Run case 1 and case 2 for every seed, score baselines, write the comparison.

    Args:
        seeds: the run seeds.
        out_dir: folder for the runs, ``reproduce.json`` (the settings: seeds, both cases'
            resolved configs with seed 0 as a template, aemrs version), ``reproduce.md`` and
            ``reproduce.csv``.
        ga: GAConfig fields to change for both cases (e.g. a smaller population).
        generations: generations per room (default: the paper's 60 and 180).
        callbacks: ``(case, seed) -> observers`` for each training run.
        threads: evaluate's worker threads.
        **fields: other TrainConfig fields (``trials``, ``test_trials``, ``steps``, ...).

    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)

    def make(case: int, seed: int) -> TrainConfig:
        return build_config(case=case, generations=generations, ga=ga, seed=seed, **fields)

    template = make(1, 0)
    runs.write_json(
        out / "reproduce.json",
        {
            "format": "aemrs-reproduce",
            "version": 1,
            "aemrs_version": _core.__version__,
            "seeds": [int(s) for s in seeds],
            "case1": make(1, 0).to_dict(),
            "case2": make(2, 0).to_dict(),
            "baselines": list(_core.BASELINES),
        },
    )
    specs = template.test_rooms
    labels = tuple(room_label(s) for s in specs)
    names = ("case1", "case2", *_core.BASELINES)
    scores: dict[str, dict[str, list[float]]] = {n: {lb: [] for lb in labels} for n in names}
    for seed in seeds:
        for case in (1, 2):
            result = _run_case(case, seed, out, make, callbacks, threads)
            for t in result.tests:
                scores[f"case{case}"][t.label].append(t.mean_pct)
        for name in _core.BASELINES:
            tests = test_baseline(
                name,
                specs,
                trials=template.test_trials,
                seed=seed,
                steps=template.steps,
                noise=template.noise,
            )
            for t in tests:
                scores[name][t.label].append(t.mean_pct)
    tests = {lb: paired_t_test(scores["case1"][lb], scores["case2"][lb]) for lb in labels}
    avg = {n: np.mean([scores[n][lb] for lb in labels], axis=0) for n in names}
    tests["average"] = paired_t_test(avg["case1"], avg["case2"])
    table = _table(tuple(seeds), specs, labels, names, scores, avg, tests)
    runs.atomic_write_text(out / "reproduce.md", table)
    runs.atomic_write_text(out / "reproduce.csv", _csv(tuple(seeds), labels, names, scores))
    return ReproduceResult(
        seeds=tuple(seeds), rooms=labels, scores=scores, tests=tests, table=table, out_dir=out
    )


def _fmt(values: Sequence[float]) -> str:
    mean, half = _ci(values)
    return f"{mean:.1f}" if math.isnan(half) else f"{mean:.1f} ± {half:.1f}"


def _p(x: float) -> str:
    return "n/a" if math.isnan(x) else (f"{x:.2g}" if x >= 1e-4 else f"{x:.1e}")


def _table(seeds, specs, labels, names, scores, avg, tests) -> str:
    head = ["room", *names, "paper case 1", "paper case 2", "p (case 1 > case 2)"]
    lines = [
        f"Exploration % of the chosen individual, mean ± 95% CI across {len(seeds)} "
        f"seed(s) ({', '.join(map(str, seeds))}); p: one-sided paired t-test across seeds.",
        "",
        "| " + " | ".join(head) + " |",
        "|" + "---|" * len(head),
    ]
    for spec, lb in zip(specs, labels, strict=True):
        paper = [f"{PAPER_TABLE[c][int(spec)]:.1f}" if spec.isdigit() else "" for c in (1, 2)]
        cells = [lb, *(_fmt(scores[n][lb]) for n in names), *paper, _p(tests[lb][1])]
        lines.append("| " + " | ".join(cells) + " |")
    paper_avg = [
        f"{np.mean([PAPER_TABLE[c][int(s)] for s in specs]):.1f}"
        if all(s.isdigit() for s in specs)
        else ""
        for c in (1, 2)
    ]
    cells = ["average", *(_fmt(avg[n]) for n in names), *paper_avg, _p(tests["average"][1])]
    lines.append("| " + " | ".join(cells) + " |")
    t, one, two = tests["average"]
    c1, c2 = float(np.mean(avg["case1"])), float(np.mean(avg["case2"]))
    verdict = "beats" if (not math.isnan(one) and one < 0.05) else "does not significantly beat"
    lines += [
        "",
        f"Case 1 ({c1:.1f}%) {verdict} case 2 ({c2:.1f}%) on the average over the test "
        f"rooms: paired t = {t:.3g}, one-sided p = {_p(one)}, two-sided p = {_p(two)} "
        f"(n = {len(seeds)} seeds).",
    ]
    return "\n".join(lines) + "\n"


def _csv(seeds, labels, names, scores) -> str:
    buf = io.StringIO()
    buf.write("controller,room,seed,exploration_pct\n")
    for n in names:
        for lb in labels:
            for s, v in zip(seeds, scores[n][lb], strict=True):
                buf.write(f'{n},"{lb}",{s},{v!r}\n')
    return buf.getvalue()
