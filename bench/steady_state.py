"""Benchmark of the vectorised steady-state model (no pytest).

    .venv/bin/python bench/steady_state.py [--quick]

Combined slip of config/pac2002_235_60R16.tir with cosine weighting (the file's method) and
with the friction ellipse (same parameters, `friction_ellipse=True`). Random inputs
kappa, alpha in [-0.3, 0.3], gamma in [-0.05, 0.05], Fz in [2000, 8000] N, Vx = LONGVL.
Prints evaluations per second (median of the repeats), microseconds per call for the 1- and
4-point batches, peak traced memory per point of one 1e6-point call, and ellipse/cosine ratios.
"""
from __future__ import annotations

import argparse
import dataclasses
import statistics
import time
import tracemalloc
from pathlib import Path

import numpy as np

import pac2002_ros as pac

TIR = Path(__file__).resolve().parents[1] / "config" / "pac2002_235_60R16.tir"
SIZES = (1, 4, 1_000, 100_000, 1_000_000)


def inputs(n: int, seed: int = 235):
    rng = np.random.default_rng(seed)
    return dict(Fz=rng.uniform(2000.0, 8000.0, n), kappa=rng.uniform(-0.3, 0.3, n),
                alpha=rng.uniform(-0.3, 0.3, n), gamma=rng.uniform(-0.05, 0.05, n))


def repeats_for(n: int, quick: bool) -> tuple[int, int]:
    """(repeats, calls per repeat): small batches are timed over many calls."""
    calls = max(1, 20_000 // n) if n < 1000 else max(1, 100_000 // n)
    reps = 5 if quick or n >= 100_000 else 9
    return reps, (max(1, calls // 10) if quick else calls)


def time_call(tp, x, reps: int, calls: int) -> float:
    """Median seconds per call."""
    pac.steady_state(tp, **x)                                   # warm-up
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        for _ in range(calls):
            pac.steady_state(tp, **x)
        times.append((time.perf_counter() - t0) / calls)
    return statistics.median(times)


def peak_bytes(tp, x) -> int:
    tracemalloc.start()
    pac.steady_state(tp, **x)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return peak


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats and calls")
    args = ap.parse_args(argv)

    cosine = pac.load_tire(TIR)
    assert not cosine.friction_ellipse, "the seed file should use cosine weighting"
    ellipse = dataclasses.replace(cosine, friction_ellipse=True)
    methods = (("cosine", cosine), ("ellipse", ellipse))

    print(f"{TIR.name}, USE_MODE {cosine.use_mode}, numpy {np.__version__}"
          + (" (--quick)" if args.quick else ""))
    print(f"{'points':>9} {'method':>8} {'evals/s':>12} {'us/call':>10} {'B/point':>9}"
          f" {'ratio e/c':>10}")
    for n in SIZES:
        x = inputs(n)
        reps, calls = repeats_for(n, args.quick)
        sec = {name: time_call(tp, x, reps, calls) for name, tp in methods}
        mem = {name: peak_bytes(tp, x) / n for name, tp in methods} if n == SIZES[-1] else {}
        for name, _ in methods:
            us = f"{sec[name] * 1e6:10.1f}" if n <= 4 else f"{'':10}"
            b = f"{mem[name]:9.0f}" if mem else f"{'':9}"
            ratio = f"{sec['ellipse'] / sec['cosine']:10.2f}" if name == "ellipse" else ""
            print(f"{n:>9} {name:>8} {n / sec[name]:12.4g} {us} {b} {ratio}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
