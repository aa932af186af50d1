"""Time integration of the rotor-blade system with diffrax.

Solver choice (measured, see ``benchmarks/bench_simulate.py`` and MODEL_NOTES):

* reduced model (default): the highest kept blade mode is a few tens of Hz, so an
  explicit adaptive Runge-Kutta method (``diffrax.Tsit5``, PID step control) is stable
  with steps of ~10-20 ms and the cheapest per step;
* full FEM: element modes reach 2-3 kHz, so the system is stiff. The default is the
  linearly implicit Rosenbrock-W method ROS34PW2
  (:class:`jaxrotor.numerics.RosenbrockW`) with the blades' linear structural equations as
  its Jacobian (:class:`jaxrotor.system.StructuralJacobian`): L-stable on the element
  modes, no Newton iterations and no Jacobian of the BEM, steps of ~80 ms set by accuracy.
  Measured on the 150 s case at the default tolerances: 3.0 s warm, 1803 steps, 2 %
  rejected; the ESDIRK ``diffrax.Kvaerno5`` (Newton with a full Jacobian through the BEM
  every step) needs ~3.8 s per simulated second, and the IMEX ``diffrax.KenCarp4`` ~13 s.

Any diffrax solver and tolerances can be passed instead.
"""

from __future__ import annotations

import diffrax
import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from .. import _validate as check
from ..errors import SimulationError
from ..numerics.rosenbrock import RosenbrockW
from .rotor_system import Loads, RotorSystem, evaluate, load_field, section_wind, structural_field, vector_field
from .state import SystemState
from .structural_jacobian import StructuralJacobian


class Simulation(eqx.Module):
    """A finished run: the saved states and the loads at those times.

    Attributes:
        ts: output times, s, (n,).
        states: :class:`SystemState` with a leading time axis.
        loads: :class:`Loads` with a leading time axis.
        stats: diffrax statistics (``num_steps``, ``num_accepted_steps``, ...).
        result: diffrax result code.
    """

    ts: Float[Array, " n"]
    states: SystemState
    loads: Loads
    stats: dict
    result: diffrax.RESULTS


def default_solver(system: RotorSystem):
    """Tsit5 for the reduced model; for the full FEM the Rosenbrock-W method ROS34PW2 with
    the structural Jacobian (module docstring)."""
    if system.structural_model == "fem":
        return RosenbrockW(jacobian=StructuralJacobian())
    return diffrax.Tsit5()


def initial_state(system: RotorSystem, rotor_speed, azimuth=0.0) -> SystemState:
    """Undeflected blades at rest relative to the rotor, turning at ``rotor_speed`` (rad/s)
    (OpenFAST's default initial condition). With ``system.inflow_model == "gdw"`` the wake
    states start at the equilibrium of the steady BEMT loads at t = 0 (thesis Fig. 2.5)."""
    inflow = None
    if system.inflow_model == "gdw":
        from ..aero.gdw import initial_states

        psi, u = section_wind(system, jnp.asarray(0.0), jnp.asarray(azimuth, float))
        vy = jnp.asarray(rotor_speed, float) * jnp.broadcast_to(system.radius, u.shape)
        inflow = jax.jit(initial_states, static_argnames="options")(
            system.turbine, u, vy, system.pitch(0.0), psi, rotor_speed=jnp.asarray(rotor_speed, float),
            wind_normal=jnp.mean(u), options=system.gdw_options)
    return SystemState.at_rest(system.n_blades, system.n_dof, rotor_speed, azimuth, inflow=inflow)


def loads_at(system: RotorSystem, ts, states: SystemState) -> Loads:
    """The :class:`Loads` at every saved time (one vmapped evaluation)."""
    return jax.vmap(lambda t, y: evaluate(system, t, y)[1])(ts, states)


IMEX_SOLVERS = (diffrax.KenCarp3, diffrax.KenCarp4, diffrax.KenCarp5)


def _solve(system, y0, t0, t1, ts, solver, rtol, atol, dt0, max_steps, progress, adjoint, fixed_step=False):
    if isinstance(solver, IMEX_SOLVERS):
        # explicit: the loads (BEM); implicit: the stiff structure (its Jacobian is cheap)
        term = diffrax.MultiTerm(diffrax.ODETerm(load_field), diffrax.ODETerm(structural_field))
    else:
        term = diffrax.ODETerm(vector_field)
    if fixed_step:
        controller = diffrax.ConstantStepSize()
    else:
        controller = diffrax.PIDController(rtol=rtol, atol=atol, pcoeff=0.0, icoeff=1.0)
    return diffrax.diffeqsolve(
        term,
        solver,
        t0,
        t1,
        dt0,
        y0,
        args=system,
        saveat=diffrax.SaveAt(ts=ts),
        stepsize_controller=controller,
        max_steps=max_steps,
        throw=False,
        progress_meter=diffrax.TqdmProgressMeter() if progress else diffrax.NoProgressMeter(),
        adjoint=adjoint,
    )


def save_times(t0, t_final, dt_save, dt0=1e-3, max_steps=1, owner="simulate"):
    """The output times ``t0, t0 + dt_save, ...`` up to ``t_final`` (s), after checking the
    time arguments (``InputError`` naming the argument and value)."""
    for name, v in (("t_final", t_final), ("dt_save", dt_save), ("dt0", dt0)):
        if check.is_concrete(v) and not np.isfinite(float(v)):
            raise check.InputError(f"{owner}.{name}: must be finite, got {v!r}")
    if check.is_concrete((t0, t_final)) and not float(t_final) > float(t0):
        raise check.InputError(f"{owner}.t_final: must be > t0 = {t0!r} s, got {t_final!r}")
    if check.is_concrete(dt_save) and not float(dt_save) > 0:
        raise check.InputError(f"{owner}.dt_save: must be > 0 s, got {dt_save!r}")
    if not isinstance(max_steps, int) or max_steps < 1:
        raise check.InputError(f"{owner}.max_steps: must be a positive integer, got {max_steps!r}")
    n_save = int(np.floor((float(t_final) - float(t0)) / float(dt_save) + 1e-9)) + 1
    return float(t0) + float(dt_save) * jnp.arange(n_save)


def simulate(
    system: RotorSystem,
    t_final: float,
    y0: SystemState,
    *,
    t0: float = 0.0,
    dt_save: float = 0.05,
    solver=None,
    rtol: float = 1e-3,
    atol: float = 1e-4,
    dt0: float = 1e-3,
    max_steps: int = 400_000,
    progress: bool = False,
    adjoint=diffrax.RecursiveCheckpointAdjoint(),
    check_result: bool = True,
    fixed_step: float | None = None,
) -> Simulation:
    """Integrate the system from ``t0`` to ``t_final`` (s), saving every ``dt_save`` (s).

    Pure and differentiable (``jax.grad`` through ``adjoint``); works under ``vmap`` over any
    array in ``system`` or ``y0`` when ``check_result=False`` (the result code is then in
    ``Simulation.result``).

    Step control: adaptive PID with ``rtol``/``atol`` (default), or ``fixed_step`` (s): a
    constant step, which makes the discrete solution a smooth function of the parameters
    (for gradient checks against finite differences, and for real-time-like runs).

    Raises:
        InputError: bad times.
        SimulationError: (``check_result``) the solver stopped early, e.g. it ran out of its
            ``max_steps`` steps.
    """
    ts = save_times(t0, t_final, dt_save, dt0, max_steps)
    solver = default_solver(system) if solver is None else solver
    if fixed_step is not None:
        dt0 = fixed_step
    # tolerances as arrays: traced, so a new tolerance does not recompile the solve
    rtol, atol = jnp.asarray(rtol, float), jnp.asarray(atol, float)
    sol = _solve_jit(system, y0, t0, t_final, ts, solver, rtol, atol, dt0, max_steps, progress, adjoint,
                     fixed_step is not None)
    if check_result and check.is_concrete(sol.result._value):
        if sol.result != diffrax.RESULTS.successful:
            steps = int(sol.stats["num_steps"])
            msg = diffrax.RESULTS[sol.result]
            raise SimulationError(
                f"simulate: the {type(solver).__name__} integration stopped early after {steps} steps "
                f"(max_steps={max_steps}): {msg}. Raise max_steps, loosen rtol/atol, or, for the "
                "full FEM, use a stiff solver (the default RosenbrockW with StructuralJacobian)."
            )
    states = sol.ys
    return Simulation(ts=ts, states=states, loads=_loads_jit(system, ts, states), stats=dict(sol.stats),
                      result=sol.result)


_solve_jit = eqx.filter_jit(_solve)
_loads_jit = eqx.filter_jit(loads_at)
