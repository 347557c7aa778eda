"""Env-steps per second of ``aemrs.envs``' vector environment, and a single env's overhead.

* The vector env (``make_vec(..., vectorization_mode="vector_entry_point")``), N = 256,
  uniformly random actions from a numpy array, room 3, noise on, 1000-step episodes: 1000
  steps after a seeded reset, with 1 and 2 threads; median of ``--repeat`` runs.
* A single env's ``step``: the core alone (a ``_core.Batch`` of one), the env itself
  (``.unwrapped``) and as ``gymnasium.make`` returns it (checker and order wrappers), in µs
  per step; the overhead is the difference to the core.
* The numpy reference step (``bench/yardstick.py``, a vectorised numpy simulator of a
  similar robot, not the aemrs model) in the same process, and the ratio.

Episodes under the env's defaults, the core's (``centre`` reading, ``additive-all`` noise).
``--markdown FILE`` writes the figures into FILE's ``bench_gym.py`` section
(``bench/speedmd.py``), as ``make results`` does for ``docs/speed.md``.

Run: ``python bench/bench_gym.py [--markdown docs/speed.md]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import gymnasium
import numpy as np
import speedmd  # beside this script
from reference import numpy_reference

import aemrs
import aemrs.envs
from aemrs._core import Batch


def vector_rate(n: int, threads: int, room: int, steps: int, repeat: int) -> float:
    envs = gymnasium.make_vec(
        aemrs.envs.ENV_ID,
        num_envs=n,
        vectorization_mode="vector_entry_point",
        room=room,
        threads=threads,
    )
    actions = np.random.default_rng(0).integers(0, 4, (steps, n))
    times = []
    for r in range(repeat + 1):
        envs.reset(seed=r)
        t = time.perf_counter()
        for a in actions:
            envs.step(a)
        times.append(time.perf_counter() - t)
    return n * steps / statistics.median(times[1:])  # the first run warms up


def per_step_us(step, actions: np.ndarray, reset, repeat: int) -> float:
    times = []
    for r in range(repeat + 1):
        reset(r)
        t = time.perf_counter()
        for a in actions:
            step(a)
        times.append((time.perf_counter() - t) / len(actions) * 1e6)
    return statistics.median(times[1:])


def single_env(room: int, steps: int, repeat: int) -> dict[str, float]:
    actions = np.random.default_rng(1).integers(0, 4, steps)
    core = Batch([aemrs.Room.bundled(room)], [0])
    one = [np.array([a]) for a in actions]
    it = iter(range(10**9))
    out = {
        "core (Batch of one)": per_step_us(
            lambda a: core.step(one[next(it) % steps]),
            actions,
            lambda r: core.reset([(0, r, 0)]),
            repeat,
        )
    }
    wrapped = gymnasium.make(aemrs.envs.ENV_ID, room=room)
    for name, env in (("env.unwrapped.step", wrapped.unwrapped), ("gymnasium.make env", wrapped)):
        out[name] = per_step_us(env.step, actions, lambda r, e=env: e.reset(seed=r), repeat)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--envs", type=int, default=256)
    parser.add_argument("--room", type=int, default=3)
    parser.add_argument("--markdown", metavar="FILE", help="write the figures into FILE")
    args = parser.parse_args()
    machine = speedmd.machine()
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    print(f"aemrs {aemrs.__version__}, gymnasium {gymnasium.__version__}, {machine}")
    print(f"load average before: {load} (a shared machine: figures are medians)")
    n = args.envs
    rates = {t: vector_rate(n, t, args.room, 1000, args.repeat) for t in (1, 2)}
    for t, rate in rates.items():
        print(
            f"vector env N={n}, room {args.room}, threads={t}: {rate / 1e6:6.2f} M env-steps/s "
            f"(median of {args.repeat})"
        )
    print(f"speed-up 2 vs 1 thread: {rates[2] / rates[1]:.2f}x")
    single = single_env(args.room, 1000, args.repeat)
    core = single["core (Batch of one)"]
    for name, us in single.items():
        extra = "" if us == core else f" (overhead {us - core:.2f} µs)"
        print(f"single env, {name}: {us:.2f} µs per step{extra}")
    ref = numpy_reference(n, 200, args.repeat)
    print(
        f"numpy reference yardstick.bench(N={n}, 200 steps, float64): "
        f"{ref / 1e6:.3f} M robot-steps/s (median of {args.repeat}); "
        f"vector env with 2 threads / numpy: {rates[2] / ref:.1f}x"
    )
    print(f"load average after: {', '.join(f'{x:.1f}' for x in os.getloadavg())}")
    if args.markdown:
        write_markdown(args, machine, rates, single, ref)


def write_markdown(args, machine, rates, single, ref) -> None:
    """The figures as the ``bench_gym.py`` section of ``args.markdown``."""
    n, core = args.envs, single["core (Batch of one)"]
    rows = [
        (f"vector env, N = {n}, room {args.room}, {t} thread{'s' if t > 1 else ''} (median of "
         f"{args.repeat})", f"{rate / 1e6:.2f} M env-steps/s, {rate / ref:,.1f}x numpy")
        for t, rate in rates.items()
    ]  # fmt: skip
    rows += [
        (f"single env `step`, {name}", f"{us:.2f} µs" + ("" if us == core else
                                                         f" ({us - core:.2f} µs over the core)"))
        for name, us in single.items()
    ]  # fmt: skip
    body = (
        "### The Gymnasium environments\n\n"
        f"`{speedmd.command()}`: aemrs {aemrs.__version__}, gymnasium {gymnasium.__version__}, "
        f"{machine}; random actions, noise on, `{aemrs.DEFAULT_FITNESS}` reading, "
        f"`{aemrs.DEFAULT_NOISE_MODEL}` noise (the env's defaults, the core's), 1000-step "
        "episodes.\n\n" + speedmd.table(rows)
    )
    speedmd.write_section(args.markdown, "bench_gym.py", body)
    print(f"wrote {args.markdown}")


if __name__ == "__main__":
    main()
