"""Steady BEM benchmark on the WindPACT 1.5 MW rotor.

Cases: the 50 x 50 Cp surface (TSR 2-14, pitch -2..30 deg), one operating
point, and the gradient of the surface w.r.t. all 17 chords and 17 twists (reverse mode
for a scalar of the surface; forward mode for its full 2500 x 34 Jacobian). Each is timed
with compile (first call of a freshly jitted function) and warm (median of 5).

The reference column is CCBlade (wisdem 4.2.9) measured on this project's 2-core machine:
4.33 s for the surface, 1.61 ms per point, 3.63 ms per point with analytic derivatives
(x 2500 for the surface Jacobian). CCBlade is not installed here (wisdem pulls a Fortran
build and OpenMDAO), so those are stored figures, measured on the same kind of machine,
not in the same run.

Run: ``python benchmarks/bench_bem.py``.
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp

import jaxrotor as jr
from _timing import cold_and_warm, print_table

CCBLADE_SURFACE_S = 4.33
CCBLADE_POINT_S = 1.61e-3
CCBLADE_POINT_WITH_DERIVATIVES_S = 3.63e-3


def main():
    turbine = jr.windpact15()
    tsr = jnp.linspace(2.0, 14.0, 50)
    pitch = jnp.radians(jnp.linspace(-2.0, 30.0, 50))
    op = jr.OperatingPoint.from_rpm_deg(10.0, 13.44, 15.0)
    x0 = (turbine.aero_blade.chord, turbine.aero_blade.twist)

    def surface_cp(chord, twist, solver=jr.InflowAngleBracket()):
        t = eqx.tree_at(lambda t: (t.aero_blade.chord, t.aero_blade.twist), turbine, (chord, twist))
        return jr.cp_surface(t, tsr, pitch, solver=solver).cp

    rows = []

    def row(name, make, args, ref):
        cold, warm = cold_and_warm(make, *args)
        rows.append((name, f"{cold:.3f}", f"{warm:.4g}", f"{ref:.4g}" if ref else "-",
                     f"{ref / warm:.0f}x" if ref else "-"))
        return warm

    row("Cp surface 50x50 (bracket)", lambda: jax.jit(lambda t: jr.cp_surface(t, tsr, pitch).cp), (turbine,),
        CCBLADE_SURFACE_S)
    row("Cp surface 50x50 (fixed point)",
        lambda: jax.jit(lambda c, tw: surface_cp(c, tw, jr.FixedPointInduction())), x0, None)
    row("single point", lambda: jax.jit(lambda t, o: jr.rotor_performance(t, o).power), (turbine, op),
        CCBLADE_POINT_S)
    row("single point (turbine closed over: dispatch only)",
        lambda: jax.jit(lambda o: jr.rotor_performance(turbine, o).power), (op,), CCBLADE_POINT_S)
    row("single point + grad(chord, twist, pitch)",
        lambda: jax.jit(jax.value_and_grad(
            lambda c, tw, p: jr.rotor_performance(
                eqx.tree_at(lambda t: (t.aero_blade.chord, t.aero_blade.twist), turbine, (c, tw)),
                jr.OperatingPoint(10.0, op.rotor_speed, p)).power, argnums=(0, 1, 2))),
        (*x0, op.pitch), CCBLADE_POINT_WITH_DERIVATIVES_S)
    row("grad of mean surface Cp wrt chord+twist (reverse)",
        lambda: jax.jit(jax.grad(lambda c, tw: jnp.mean(surface_cp(c, tw)), argnums=(0, 1))), x0, None)
    row("Jacobian of surface wrt chord+twist (2500x34, fwd)",
        lambda: jax.jit(jax.jacfwd(surface_cp, argnums=(0, 1))), x0, 2500 * CCBLADE_POINT_WITH_DERIVATIVES_S)

    print(f"jax {jax.__version__}, devices {jax.devices()}")
    print_table("Steady BEM, WindPACT 1.5 MW (reference: CCBlade on the same kind of 2-core machine)", rows)


if __name__ == "__main__":
    main()
