"""Batched runs: one simulation per value of a parameter, in one call.

``sweep(system, y0, values, t_final, where=...)`` sets ``where(system)`` (any primary input
of the system: the wind speed, a shear exponent, an aerodynamic property, ...) to each entry
of ``values``; ``sweep(system, y0, values, t_final, build=...)`` builds each member's system
from its value (a fault magnitude, a structural property). Three strategies, same results:

* ``"map"`` (default): ``jax.lax.map`` over the cases inside one compiled function: one
  compile, cases run one after another. On CPU this is the fastest: each adaptive solve
  stops as soon as *it* is done.
* ``"vmap"``: ``jax.vmap`` of the solve: one batched while loop that runs until the
  slowest member finishes, with every member doing the work of every step. Tiny matrices
  do not batch well on CPU (measured about 2x slower than ``map`` here, see
  ``benchmarks/bench_simulate.py``); on a GPU this is the one to use.
* ``"loop"``: a Python loop over compiled single runs (same compile as one run).

With several local devices (GPUs, or CPU devices made with XLA's
``--xla_force_host_platform_device_count``) ``"map"`` and ``"vmap"`` shard the members
across them (``jax.shard_map`` on a one-axis mesh ``("member",)``: each device maps or
vmaps its own members, the system replicated; the batch padded with copies of its first
member to a multiple of the device count, the copies dropped after). On one device the
path is the unsharded one.
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from .. import _validate as check
from ..system import (RotorSystem, RunStatus, Simulation, SolveSettings, SystemState, default_solver, loads_at,
                     refine_status, save_times, solve)

METHODS = ("map", "vmap", "loop")
"""The choices of :func:`sweep`'s ``method`` (module docstring)."""




def sweep(
    system: RotorSystem,
    y0: SystemState,
    values,
    t_final: float,
    *,
    where=None,
    build=None,
    method: str = "map",
    dt_save: float = 0.05,
    solver=None,
    rtol: float = 1e-3,
    atol: float = 1e-4,
    dt0: float = 1e-3,
    max_steps: int = 400_000,
    y0_batched: bool = False,
    devices=None,
) -> Simulation:
    """Simulate once per entry of ``values`` (leading axis).

    Each member is either ``system`` with ``where(system)`` replaced by the entry, or the
    system ``build(value)``.

    Args:
        system: the system (with ``build``: the one whose solver and compiled shape the
            members share; ``build(values[0])`` is a good choice).
        y0: initial state of every member.
        values: one entry per member (leading axis): an array, or a pytree of arrays
            with a common leading axis (e.g. stacked wind fields and pitch schedules
            for ``where=lambda s: (s.wind, s.pitch)``).
        t_final: end time, s.
        where: a path into the system's primary inputs (``lambda s: s.wind.speed``,
            ``lambda s: s.turbine.aero_blade.chord``, ``lambda s: s.structure.hub_inertia``):
            whatever the right-hand side derives from them is derived per member
            (:func:`jaxrotor.system.prepare`). The turbine's ``structural_blade`` is the
            source the structure was *built* from, so a path into it is refused: use
            ``build``.
        build: ``value -> RotorSystem``, traced once (e.g. a fault magnitude through
            :func:`jaxrotor.system.build_system`); every member must have the structure of
            ``system``.
        method: one of :data:`METHODS`: ``"map"``, ``"vmap"`` or ``"loop"`` (module
            docstring).
        dt_save: output interval, s (as :func:`jaxrotor.system.simulate`).
        solver: a diffrax solver (default :func:`jaxrotor.system.default_solver` of
            ``system``).
        rtol: relative tolerance of the step control (traced: a new tolerance does not
            recompile).
        atol: absolute tolerance of the step control (traced).
        dt0: first step, s.
        max_steps: step limit.
        y0_batched: ``y0`` has the members' leading axis (one initial state each).
        devices: the devices to shard the members across (default
            ``jax.local_devices()``; one device: no sharding; module docstring).

    Returns:
        A :class:`jaxrotor.system.Simulation` whose arrays have a leading batch axis. The batch never
        raises for a bad member: each member's outcome is in ``status``
        (:class:`jaxrotor.system.RunStatus`), ``t_end`` and ``messages()``; the other
        members are unaffected.

    Raises:
        InputError: an unknown method, bad times, neither or both of ``where`` and
            ``build``, a ``where`` into ``turbine.structural_blade``, or a system with a
            blade break.
    """
    check.one_of("sweep.method", method, METHODS)
    if (where is None) == (build is None):
        raise check.InputError("sweep: give exactly one of where= (a path into the system's inputs) and build= "
                               "(value -> RotorSystem)")
    if where is not None:
        _check_where(system, where)
    values = _as_values(values)
    member = lambda tree, i: jax.tree_util.tree_map(lambda a: a[i], tree)  # noqa: E731
    n = int(jax.tree_util.tree_leaves(values)[0].shape[0])
    if system.blade_break is not None or (build is not None and build(member(values, 0)).blade_break is not None):
        raise check.InputError("sweep: a blade break (BrokenBlade) is not supported in a sweep yet: run its members "
                               "with simulate")
    y0s = y0 if y0_batched else jax.tree_util.tree_map(lambda a: jnp.broadcast_to(a, (n, *jnp.shape(a))), y0)
    ts = jnp.asarray(save_times(0.0, t_final, dt_save, dt0, max_steps, owner="sweep"))
    solver = default_solver(system) if solver is None else solver
    settings = SolveSettings(solver=solver, rtol=jnp.asarray(rtol, float), atol=jnp.asarray(atol, float),
                             dt0=jnp.asarray(dt0, float), max_steps=int(max_steps))
    t1 = jnp.asarray(t_final, float)
    make = _Replace(where) if where is not None else _Build(build)
    devices = jax.local_devices() if devices is None else list(devices)
    if method == "loop":
        sims = [_one_jit(system, member(y0s, i), member(values, i), ts, t1, make, settings) for i in range(n)]
        batch = jax.tree_util.tree_map(lambda *xs: jnp.stack(xs), *sims)
    elif len(devices) > 1:
        batch = _sharded(system, y0s, values, ts, t1, make, settings, method, devices)
    else:
        batch = (_map_jit if method == "map" else _vmap_jit)(system, y0s, values, ts, t1, make, settings)
    status = batch.status
    for i in map(int, np.flatnonzero(np.asarray(status) == RunStatus.step_size_collapse)):
        y_end = jax.tree_util.tree_map(lambda x: x[i], batch.y_end)
        status = status.at[i].set(refine_status(make(system, member(values, i)), status[i], batch.t_end[i],
                                                batch.last_step[i], y_end))
    return eqx.tree_at(lambda b: b.status, batch, status)


def _sharded(system, y0s, values, ts, t1, make, settings, method, devices) -> Simulation:
    """The batch with its members sharded across ``devices`` (module docstring)."""
    from jax.sharding import Mesh, NamedSharding, PartitionSpec

    n, k = int(jax.tree_util.tree_leaves(values)[0].shape[0]), len(devices)
    pad = -n % k
    grow = lambda a: jnp.concatenate([a, jnp.repeat(a[:1], pad, axis=0)]) if pad else a  # noqa: E731
    mesh = Mesh(np.asarray(devices), ("member",))
    spread = NamedSharding(mesh, PartitionSpec("member"))
    y0s, values = (jax.device_put(jax.tree_util.tree_map(grow, t), spread) for t in (y0s, values))
    batch = _shard_jit(system, y0s, values, ts, t1, make, settings, method, mesh)
    return jax.tree_util.tree_map(lambda a: a[:n], batch) if pad else batch


def _as_values(values):
    """Numbers as one float array; a pytree (stacked modules) leaf by leaf."""
    try:
        return jnp.asarray(np.asarray(values, float))
    except (TypeError, ValueError):
        return jax.tree_util.tree_map(jnp.asarray, values)


def _check_where(system: RotorSystem, where) -> None:
    """A ``where`` must not land in the turbine's structural blade (the structure is built
    from it once; it would not follow)."""
    try:
        target = jax.tree_util.tree_leaves(where(system))
    except Exception as err:  # noqa: BLE001 - a user function: report what it did
        raise check.InputError(f"sweep.where: cannot be applied to the system ({type(err).__name__}: {err})") from None
    blade = system.turbine.structural_blade
    ids = {id(x) for x in jax.tree_util.tree_leaves(blade)} if blade is not None else set()
    if any(id(x) in ids for x in target):
        raise check.InputError("sweep.where: points into turbine.structural_blade, from which the structure was "
                               "built once; a change there would not reach the structure: use build=lambda v: "
                               "build_system(...) instead")


class _Replace(eqx.Module):
    where: object = eqx.field(static=True)

    def __call__(self, system, v):
        return eqx.tree_at(self.where, system, v)


class _Build(eqx.Module):
    build: object = eqx.field(static=True)

    def __call__(self, system, v):
        del system
        return self.build(v)


def _one(system, y0, v, ts, t1, make, settings):
    s = make(system, v)
    run = solve(s, y0, 0.0, t1, ts, settings)
    return Simulation(ts=ts, states=run.ys, loads=loads_at(s, ts, run.ys), stats=run.stats, result=run.result,
                      status=run.status, t_end=run.t_end, last_step=run.last_step, y_end=run.y_end)


# module-level compiled functions: the same (where or build, settings' static part) reuses the compilation
_one_jit = eqx.filter_jit(_one)
_map_jit = eqx.filter_jit(lambda system, y0s, values, ts, t1, make, settings: jax.lax.map(
    lambda m: _one(system, m[0], m[1], ts, t1, make, settings), (y0s, values)))
_vmap_jit = eqx.filter_jit(lambda system, y0s, values, ts, t1, make, settings: jax.vmap(
    lambda y0, v: _one(system, y0, v, ts, t1, make, settings))(y0s, values))


@eqx.filter_jit
def _shard_jit(system, y0s, values, ts, t1, make, settings, method, mesh):
    """Each device's members by ``lax.map`` or ``vmap`` (``method``), under ``shard_map``."""
    from jax.sharding import PartitionSpec

    def local(y, v):
        if method == "map":
            return jax.lax.map(lambda m: _one(system, m[0], m[1], ts, t1, make, settings), (y, v))
        return jax.vmap(lambda y0, vv: _one(system, y0, vv, ts, t1, make, settings))(y, v)

    spec = PartitionSpec("member")
    return jax.shard_map(local, mesh=mesh, in_specs=(spec, spec), out_specs=spec, check_vma=False)(y0s, values)
