"""Wind-input benchmark: turbulence generation (one field, 64 seeds vmapped) and .bts
reading. Prints a table.

    python benchmarks/bench_wind.py [--seeds 64] [--duration 600] [--dt 0.05] [--grid 7]

"Cold" times include tracing and XLA compilation (first call); "warm" times are the best
of ``--repeat`` later calls with new keys.
"""

from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time

import jax
import numpy as np

import jaxrotor  # noqa: F401  (float64)
from jaxrotor.wind import TurbulenceParams, generate_turbulence, read_bts, write_bts


def _timed(fn, *args):
    t0 = time.perf_counter()
    out = fn(*args)
    jax.block_until_ready(out)
    return time.perf_counter() - t0, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=64)
    ap.add_argument("--duration", type=float, default=600.0, help="record length, s")
    ap.add_argument("--dt", type=float, default=0.05, help="time step, s")
    ap.add_argument("--grid", type=int, default=7, help="ny = nz")
    ap.add_argument("--components", type=int, default=3, choices=(1, 3))
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()

    p = TurbulenceParams(
        12.0, hub_height=84.0, width=84.0, height=84.0, ny=args.grid, nz=args.grid,
        dt=args.dt, duration=args.duration, components=args.components,
    )
    one = jax.jit(generate_turbulence)
    many = jax.jit(jax.vmap(generate_turbulence, in_axes=(None, 0)))
    rows = []

    cold, field = _timed(one, p, jax.random.key(0))
    warm = min(_timed(one, p, jax.random.key(i + 1))[0] for i in range(args.repeat))
    rows.append(("generate 1 field", cold, warm))

    keys = [jax.random.split(jax.random.key(100 + i), args.seeds) for i in range(args.repeat + 1)]
    cold_b, batch = _timed(many, p, keys[0])
    warm_b = min(_timed(many, p, k)[0] for k in keys[1:])
    rows.append((f"generate {args.seeds} seeds (vmap)", cold_b, warm_b))

    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "bench.bts")
        field3 = field
        write_bts(path, field3)
        size = os.path.getsize(path)
        t_write = min(_timed(write_bts, path, field3)[0] for _ in range(args.repeat))
        times = []
        for _ in range(args.repeat + 1):
            t0 = time.perf_counter()
            back = read_bts(path)
            jax.block_until_ready(back.data)
            times.append(time.perf_counter() - t0)
        rows.append((f"read_bts ({size / 2**20:.1f} MiB)", times[0], min(times[1:])))
        rows.append((f"write_bts ({size / 2**20:.1f} MiB)", float("nan"), t_write))

    nt = p.n_steps
    print(
        f"jaxrotor.wind benchmark | {jax.default_backend()} ({jax.devices()[0].device_kind}), "
        f"{os.cpu_count()} CPUs, {platform.python_version()}, jax {jax.__version__}"
    )
    print(
        f"field: {args.grid}x{args.grid} grid, {nt} steps (dt {args.dt} s, {args.duration:g} s), "
        f"{args.components} component(s), {(nt - 1) // 2} frequencies x {args.grid**2}^2 Cholesky"
    )
    print(f"{'task':<34}{'cold (s)':>12}{'warm (s)':>12}")
    for name, c, w in rows:
        cs = "-" if np.isnan(c) else f"{c:.3f}"
        print(f"{name:<34}{cs:>12}{w:>12.3f}")
    per_seed = warm_b / args.seeds
    print(f"warm batch: {per_seed * 1e3:.1f} ms per seed ({warm / per_seed:.1f}x faster than one-at-a-time)")
    assert np.all(np.isfinite(np.asarray(batch.data)))


if __name__ == "__main__":
    main()
