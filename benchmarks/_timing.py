"""Timing helpers shared by the benchmark scripts."""

from __future__ import annotations

import statistics
import time

import jax


def block(x):
    """Wait for every array in ``x``."""
    return jax.tree_util.tree_map(lambda v: v.block_until_ready() if hasattr(v, "block_until_ready") else v, x)


def cold_and_warm(make_fn, *args, repeats: int = 5):
    """(first call incl. tracing + compile, median of ``repeats`` warm calls), seconds.

    ``make_fn()`` must return a freshly jitted function so that the first call compiles.
    """
    fn = make_fn()
    t0 = time.perf_counter()
    block(fn(*args))
    cold = time.perf_counter() - t0
    warm = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        block(fn(*args))
        warm.append(time.perf_counter() - t0)
    return cold, statistics.median(warm)


def print_table(title: str, rows, headers=("case", "with compile (s)", "warm (s)", "reference (s)", "speed-up")):
    print(f"\n{title}")
    widths = [max(len(str(h)), 12) for h in headers]
    widths[0] = max(widths[0], *(len(r[0]) for r in rows))
    print("  ".join(str(h).ljust(w) for h, w in zip(headers, widths)))
    for r in rows:
        print("  ".join(str(c).ljust(w) for c, w in zip(r, widths)))
