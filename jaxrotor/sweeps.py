"""Batched runs: one simulation per value of a parameter, in one call.

``sweep(system, y0, where, values, t_final, method=...)`` sets ``where(system)`` (any array
leaf of the system pytree: the wind speed, a shear exponent, a fault magnitude, ...) to each
entry of ``values`` and integrates each case. Three strategies, same results:

* ``"map"`` (default): ``jax.lax.map`` over the cases inside one compiled function: one
  compile, cases run one after another. On CPU this is the fastest: each adaptive solve
  stops as soon as *it* is done.
* ``"vmap"``: ``jax.vmap`` of the solve: one batched while loop that runs until the
  slowest member finishes, with every member doing the work of every step. Tiny matrices
  do not batch well on CPU (measured about 2x slower than ``map`` here, see
  ``benchmarks/bench_simulate.py``); on a GPU this is the one to use.
* ``"loop"``: a Python loop over compiled single runs (same compile as one run).
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp

from . import _validate as check
from .system.integrate import Simulation, SolveSettings, _solve, default_solver, loads_at, save_times
from .system.rotor_system import RotorSystem
from .system.state import SystemState

METHODS = ("map", "vmap", "loop")


def sweep(
    system: RotorSystem,
    y0: SystemState,
    where,
    values,
    t_final: float,
    *,
    method: str = "map",
    dt_save: float = 0.05,
    solver=None,
    rtol: float = 1e-3,
    atol: float = 1e-4,
    dt0: float = 1e-3,
    max_steps: int = 400_000,
) -> Simulation:
    """Simulate ``system`` once per entry of ``values`` (leading axis), with
    ``where(system)`` replaced by that entry.

    ``where`` must point at a primary input (wind, pitch schedule, turbine aerodynamics):
    the arrays that :func:`jaxrotor.system.make_system` derives from the structure are not
    rebuilt here; for structural parameters build the systems with ``make_system``.

    Returns:
        a :class:`Simulation` whose arrays have a leading batch axis. The batch never
        raises for a bad member: each member's outcome is in ``status``
        (:class:`jaxrotor.system.RunStatus`), ``t_end`` and ``messages()``; the other
        members are unaffected.
    """
    if method not in METHODS:
        raise check.InputError(f"sweep.method: one of {METHODS}, got {method!r}")
    values = jnp.asarray(values, float)
    ts = jnp.asarray(save_times(0.0, t_final, dt_save, dt0, max_steps, owner="sweep"))
    solver = default_solver(system) if solver is None else solver
    settings = SolveSettings(solver=solver, rtol=jnp.asarray(rtol, float), atol=jnp.asarray(atol, float),
                             dt0=jnp.asarray(dt0, float), max_steps=int(max_steps))
    t1 = jnp.asarray(t_final, float)
    if method == "loop":
        sims = [_one_jit(system, y0, v, ts, t1, where, settings) for v in values]
        return jax.tree_util.tree_map(lambda *xs: jnp.stack(xs), *sims)
    return (_map_jit if method == "map" else _vmap_jit)(system, y0, values, ts, t1, where, settings)


def _one(system, y0, v, ts, t1, where, settings):
    s = eqx.tree_at(where, system, v)
    run = _solve(s, y0, 0.0, t1, ts, settings)
    return Simulation(ts=ts, states=run.ys, loads=loads_at(s, ts, run.ys), stats=run.stats, result=run.result,
                      status=run.status, t_end=run.t_end, last_step=run.last_step)


# module-level compiled functions: the same (where, settings' static part) reuses the compilation
_one_jit = eqx.filter_jit(_one)
_map_jit = eqx.filter_jit(lambda system, y0, values, ts, t1, where, settings: jax.lax.map(
    lambda v: _one(system, y0, v, ts, t1, where, settings), values))
_vmap_jit = eqx.filter_jit(lambda system, y0, values, ts, t1, where, settings: jax.vmap(
    lambda v: _one(system, y0, v, ts, t1, where, settings))(values))
