"""Coupled-simulation benchmark.

Cases: the default job (150 s at 15 m/s, pitch 15 deg, from 10 rpm, reduced structure,
Tsit5) warm and with compile; the full FEM over 150 s with its default solver (the
Rosenbrock-W method ROS34PW2 with the structural Jacobian) and, over ``--fem-seconds``
(extrapolated to 150 s; 0 skips it), with the ESDIRK ``Kvaerno5``; a batch of turbulent
seeds with ``lax.map``, ``vmap`` and a loop; the gradient of a run's mean rotor speed and
tip deflection w.r.t. all blade mass and stiffness station scalings.

OpenFAST v5 takes 38-44 s wall for the 150 s case on this machine (a stored measurement,
not run here); the ratio column uses 41 s.

Run: ``python benchmarks/bench_simulate.py [--fem-seconds 1] [--batch 64] [--batch-seconds 20]``.
"""

from __future__ import annotations

import argparse
import time

import diffrax
import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

import jaxrotor as jr
from jaxrotor import structure as st
from jaxrotor import system as sy
from jaxrotor.sweeps import sweep
from jaxrotor.wind import TurbulenceParams, generate_turbulence

OPENFAST_S = 41.0


def timed(fn):
    t0 = time.perf_counter()
    out = fn()
    jax.block_until_ready(out)
    return time.perf_counter() - t0, out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--fem-seconds", type=float, default=1.0)
    ap.add_argument("--batch", type=int, default=64)
    ap.add_argument("--batch-seconds", type=float, default=20.0)
    ap.add_argument("--grad-seconds", type=float, default=60.0)
    args = ap.parse_args()
    turbine = jr.windpact15()
    rows = []
    opts = st.StructureOptions(rotor_coupling=False)

    system = sy.build_system(turbine, wind=15.0, pitch=np.radians(15.0), structure_options=opts)
    y0 = sy.initial_state(system, jr.units.rpm_to_rad_s(10.0))
    run = lambda: sy.simulate(system, 150.0, y0).states.rotor_speed  # noqa: E731
    cold, _ = timed(run)
    warm, _ = timed(run)
    rows.append(("150 s, reduced 2+1 modes, Tsit5", cold, warm, OPENFAST_S))

    tight, _ = timed(lambda: sy.simulate(system, 150.0, y0, rtol=1e-7, atol=1e-8).states.rotor_speed)
    ds_default = sy.to_dataset(system, sy.simulate(system, 150.0, y0))
    ds_tight = sy.to_dataset(system, sy.simulate(system, 150.0, y0, rtol=1e-7, atol=1e-8))
    acc = {k: abs(a / b - 1) for (k, a), b in zip(sy.summary(ds_default).items(), sy.summary(ds_tight).values())
           if isinstance(a, float)}
    rows.append(("150 s, reduced, rtol 1e-7 (accuracy reference)", tight, tight, OPENFAST_S))

    gdw = sy.build_system(turbine, wind=15.0, pitch=np.radians(15.0), structure_options=opts, inflow_model="gdw")
    y0g = sy.initial_state(gdw, jr.units.rpm_to_rad_s(10.0))
    run_g = lambda: sy.simulate(gdw, 150.0, y0g).states.rotor_speed  # noqa: E731
    cold, _ = timed(run_g)
    warm, _ = timed(run_g)
    rows.append(("150 s, reduced, GDW inflow (10 wake states)", cold, warm, OPENFAST_S))

    coupled = sy.build_system(turbine, wind=15.0, pitch=np.radians(15.0))
    run_c = lambda: sy.simulate(coupled, 150.0, y0).states.rotor_speed  # noqa: E731
    cold, _ = timed(run_c)
    warm, _ = timed(run_c)
    rows.append(("150 s, reduced, rotor coupling on", cold, warm, OPENFAST_S))

    fem = sy.build_system(turbine, wind=15.0, pitch=np.radians(15.0), structure_options=opts, structural_model="fem")
    y0f = sy.initial_state(fem, jr.units.rpm_to_rad_s(10.0))
    run_f = lambda: sy.simulate(fem, 150.0, y0f).states.rotor_speed  # noqa: E731  default: ROS34PW2
    cold, _ = timed(run_f)
    warm, _ = timed(run_f)
    rows.append(("150 s, full FEM (181 DOF), Rosenbrock-W ROS34PW2", cold, warm, OPENFAST_S))
    if args.fem_seconds > 0:  # the ESDIRK alternative over a short run, extrapolated
        tf = args.fem_seconds
        run_k = lambda: sy.simulate(fem, tf, y0f, solver=diffrax.Kvaerno5()).states.rotor_speed  # noqa: E731
        cold, _ = timed(run_k)
        warm, _ = timed(run_k)
        rows.append((f"150 s, full FEM, Kvaerno5 [{tf:g} s x {150.0 / tf:g}]", cold, warm * 150.0 / tf, OPENFAST_S))

    # turbulent batch
    params = TurbulenceParams(15.0, duration=args.batch_seconds + 10.0, shear_exponent=0.2)
    keys = jax.random.split(jax.random.key(0), args.batch)
    t_gen, fields = timed(lambda: eqx.filter_jit(jax.vmap(lambda k: generate_turbulence(params, k)))(keys))
    tsys = sy.build_system(turbine, wind=jax.tree_util.tree_map(lambda a: a[0] if eqx.is_array(a) else a, fields),
                           pitch=np.radians(15.0), structure_options=opts)
    y0t = sy.initial_state(tsys, jr.units.rpm_to_rad_s(19.0))
    where = lambda s: s.wind.data  # noqa: E731
    for method in ("map", "vmap", "loop"):
        n = args.batch if method != "loop" else min(args.batch, 8)
        t_m, _ = timed(lambda: sweep(tsys, y0t, fields.data[:n], args.batch_seconds, where=where, method=method).states.rotor_speed)
        rows.append((f"{n} turbulent seeds x {args.batch_seconds:g} s ({method}, incl. compile)", t_m, t_m / n,
                     OPENFAST_S * args.batch_seconds / 150.0))

    # gradient w.r.t. station scalings of mass and stiffness (63 parameters)
    sb = turbine.structural_blade
    tg = args.grad_seconds

    def loss(scales):
        blade = eqx.tree_at(lambda b: (b.mass_density, b.flap_stiffness, b.edge_stiffness), sb,
                            (sb.mass_density * scales[0], sb.flap_stiffness * scales[1], sb.edge_stiffness * scales[2]))
        t2 = eqx.tree_at(lambda t: t.structural_blade, turbine, blade)
        model = st.modal_reduction(st.build_rotor_model(t2, options=opts), 2, 1, rotor_speed=2.1, pitch=np.radians(15.0))
        s2 = sy.RotorSystem(t2, model, system.wind, system.pitch, structural_model=system.structural_model)
        sim = sy.simulate(s2, tg, sy.initial_state(s2, jr.units.rpm_to_rad_s(19.0)), dt_save=0.5, check_result=False)
        return jnp.mean(sim.states.rotor_speed) + jnp.mean(sim.loads.tip_oop)

    grad = jax.jit(jax.grad(loss))
    x = jnp.ones((3, sb.mass_density.shape[0]))
    cold, _ = timed(lambda: grad(x))
    warm, _ = timed(lambda: grad(x))
    rows.append((f"grad of {tg:g} s run wrt 63 mass/stiffness scalings", cold, warm, None))

    print(f"jax {jax.__version__}, {jax.devices()}")
    print("default tolerances (rtol 1e-3, atol 1e-4) vs rtol 1e-7, relative difference of the 30 s statistics:")
    for k, v in acc.items():
        print(f"  {k:<24} {v:.1e}")
    print(f"turbulence generation, {args.batch} seeds vmapped (incl. compile): {t_gen:.2f} s")
    print(f"\n{'case':<62} {'with compile (s)':>16} {'warm (s)':>10} {'OpenFAST (s)':>13} {'ratio':>7}")
    for name, c, w, ref in rows:
        ratio = f"{ref / w:.1f}x" if ref else "-"
        print(f"{name:<62} {c:>16.2f} {w:>10.3f} {(f'{ref:.1f}' if ref else '-'):>13} {ratio:>7}")


if __name__ == "__main__":
    main()
