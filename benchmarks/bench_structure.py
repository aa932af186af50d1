"""Benchmark of the blade structural layer (jaxrotor.structure) on the WindPACT 1.5 MW blade.

Prints a table: time to assemble the FEM matrices and get the first 6 modes at one rotor
speed (incl. compile, and warm), a vmapped Campbell diagram over 50 rotor speeds (incl.
compile, and warm), and one evaluation of the coupled rotor equations (full FEM and a 4+4
mode reduced model). pyBModes needs about 0.4 s per rotor speed, for scale.

Run: ``.venv/bin/python benchmarks/bench_structure.py [--elements 15] [--repeat 20]``
"""

from __future__ import annotations

import argparse
import time

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

import jaxrotor as jr
from jaxrotor import structure as S

PYBMODES_PER_SPEED = 0.4  # s, for scale


def _timed(fn, *args, repeat=20):
    t0 = time.perf_counter()
    jax.block_until_ready(fn(*args))
    first = time.perf_counter() - t0
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        jax.block_until_ready(fn(*args))
        times.append(time.perf_counter() - t0)
    return first, float(np.median(times))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--elements", type=int, default=15)
    ap.add_argument("--repeat", type=int, default=20)
    args = ap.parse_args(argv)
    m = args.elements
    turbine = jr.windpact15()
    sb, rotor = turbine.structural_blade, turbine.rotor
    opts = S.StructureOptions()

    @jax.jit
    def modes_at(sb, omega, pitch):
        ops = S.fem_operators(S.element_properties(sb, rotor.hub_radius, rotor.tip_radius, m), opts)
        return S.blade_modes(ops, opts, omega, pitch).frequencies_hz[:6]

    @jax.jit
    def campbell_50(sb, omegas, pitch):
        ops = S.fem_operators(S.element_properties(sb, rotor.hub_radius, rotor.tip_radius, m), opts)
        return jax.vmap(lambda w: S.blade_modes(ops, opts, w, pitch).frequencies_hz[:6])(omegas)

    omega = jnp.asarray(20.3 * np.pi / 30)
    pitch = jnp.asarray(0.0)
    omegas = jnp.linspace(0.0, 25.0, 50) * np.pi / 30
    rows = []
    c1, w1 = _timed(modes_at, sb, omega, pitch, repeat=args.repeat)
    rows.append(("assemble + 6 modes, 1 rotor speed", c1, w1, PYBMODES_PER_SPEED))
    c2, w2 = _timed(campbell_50, sb, omegas, pitch, repeat=args.repeat)
    rows.append(("Campbell, 50 rotor speeds (vmap)", c2, w2, 50 * PYBMODES_PER_SPEED))

    model = S.build_rotor_model(turbine, m)
    red = S.modal_reduction(model, 4, 4)
    acc = eqx.filter_jit(S.accelerations)
    for name, mdl in (("full FEM", model), ("reduced 4+4 modes", red)):
        q = jnp.zeros((3, mdl.n_dof))
        c, w = _timed(acc, mdl, q, q, jnp.asarray(0.3), omega, pitch, repeat=args.repeat)
        rows.append((f"accelerations, {name} ({1 + 3 * mdl.n_dof} DOF)", c, w, None))

    print(f"jaxrotor.structure benchmark: WindPACT 1.5 MW blade, {m} elements, "
          f"{jax.devices()[0].platform}, float64")
    print(f"{'case':<44} {'incl. compile (s)':>18} {'warm (s)':>12} {'pyBModes (s)':>13} "
          f"{'x faster (compile)':>19} {'x faster (warm)':>16}")
    for name, c, w, ref in rows:
        ref_s = f"{ref:13.1f}" if ref else f"{'-':>13}"
        rc = f"{ref / c:19.1f}" if ref else f"{'-':>19}"
        rw = f"{ref / w:16.0f}" if ref else f"{'-':>16}"
        print(f"{name:<44} {c:18.3f} {w:12.6f} {ref_s} {rc} {rw}")
    f = np.asarray(modes_at(sb, omega, pitch))
    print(f"first 6 frequencies at 20.3 rpm (Hz): {np.round(f, 4).tolist()}")


if __name__ == "__main__":
    main()
