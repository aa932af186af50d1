"""GDW (Peters-He) element-load evaluation vs the steady BEMT, WindPACT 1.5 MW, 3 blades.

Cases, each jitted, timed with compile (first call) and warm (median of repeated calls):

* ``solve_sections`` (bracketed BEMT, 3 x 17 sections): the baseline;
* ``gdw_section_loads`` with ``swirl="bem"`` (the thesis: a' from a BEMT solve each
  evaluation; default fallback rule on): BEMT + GDW, so never cheaper than the baseline;
* ``gdw_section_loads`` with ``swirl="momentum"``, no fallback (AeroDyn 14: a' from the
  GDW axial induction; no root finding at all);
* a single RK4 step of the GDW states (4 evaluations), momentum swirl.

Run: ``python benchmarks/bench_gdw.py``.
"""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp

import jaxrotor as jr
from jaxrotor.aero import gdw
from jaxrotor.aero import section_radius, solve_sections
from _timing import cold_and_warm, print_table


def _time(fn, *args, repeats=200):
    """(first call incl. compile, median warm call) of an already jitted ``fn``, s."""
    return cold_and_warm(lambda: fn, *args, repeats=repeats)


def main():
    turbine = jr.windpact15()
    r = section_radius(turbine)
    om = 16.24 * math.pi / 30.0
    vx = jnp.full((3, r.shape[0]), 12.0)
    vy = om * jnp.broadcast_to(r, vx.shape)
    psi = 2.0 * math.pi * jnp.arange(3) / 3.0
    pitch = jnp.asarray(math.radians(15.0))
    s0 = jax.jit(gdw.initial_states)(turbine, vx, vy, pitch, psi)

    bem = jax.jit(lambda vx, vy, p: solve_sections(turbine, vx, vy, p).normal_load)
    opt_bem = gdw.GDWOptions()
    opt_mom = gdw.GDWOptions(swirl="momentum", fallback="none")
    g_bem = jax.jit(lambda s, vx, vy, p, a: gdw.gdw_section_loads(turbine, s, vx, vy, p, a, om, options=opt_bem))
    g_mom = jax.jit(lambda s, vx, vy, p, a: gdw.gdw_section_loads(turbine, s, vx, vy, p, a, om, options=opt_mom))

    def rk4(s, a, dt=0.05):
        def f(s, a):
            return gdw.gdw_section_loads(turbine, s, vx, vy, pitch, a, om, options=opt_mom).derivative

        k1 = f(s, a)
        k2 = f(s + 0.5 * dt * k1, a + 0.5 * dt * om)
        k3 = f(s + 0.5 * dt * k2, a + 0.5 * dt * om)
        k4 = f(s + dt * k3, a + dt * om)
        return s + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)

    rows = []
    base = None
    for name, fn, args in [
        ("BEMT solve_sections (3 x 17)", bem, (vx, vy, pitch)),
        ("GDW loads, swirl=bem + fallback (thesis)", g_bem, (s0, vx, vy, pitch, psi)),
        ("GDW loads, swirl=momentum, no fallback", g_mom, (s0, vx, vy, pitch, psi)),
        ("GDW RK4 step (4 evaluations, momentum)", jax.jit(rk4), (s0, psi)),
    ]:
        cold, warm = _time(fn, *args)
        base = warm if base is None else base
        rows.append((name, f"{cold:.3f}", f"{1e6 * warm:.1f}", f"{warm / base:.2f}"))
    print_table("GDW vs BEMT per evaluation (CPU, float64)", rows,
                headers=("case", "with compile (s)", "warm (us)", "relative to BEMT"))


if __name__ == "__main__":
    main()
