"""Time integration of the rotor-blade system with diffrax, failing fast and saying why.

Solver choice (measured, see ``benchmarks/bench_simulate.py``):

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

Failure. A run that cannot go on stops at once and reports a :class:`RunStatus`:

* a non-finite accepted state (NaN or inf) ends the solve through a ``diffrax.Event``;
* a non-finite derivative makes every step fail its error test (diffrax turns a NaN error
  estimate into inf), so the step size collapses; the PID controller's floor
  :data:`DT_MIN` ends the solve within about ten rejected steps instead of after
  ``max_steps`` (400,000 steps and 94 s were measured for a NaN pitch without it);
* ``max_steps`` ends a run that is merely too long.

The controller records the last accepted time, state and step size, so that
:func:`simulate` can name the time, the state component and the likely cause
(:class:`jaxrotor.SimulationError`); a batch (:func:`jaxrotor.sweeps.sweep`) returns each
member's status instead of raising.
"""

from __future__ import annotations

import enum

import diffrax
import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float, Int

from .. import _validate as check
from ..aero import gdw
from ..control import ControllerState, needs_wind_estimate
from ..errors import SimulationError
from ..numerics import RosenbrockW
from ._rotor_system import (Loads, PreparedSystem, RotorSystem, after_break, before_break, evaluate, load_field,
                           hub_wind, prepare, section_wind, structural_field, vector_field)
from ._state import SystemState
from ._structural_jacobian import StructuralJacobian

#: Smallest step (s) the adaptive controller may take before the run is declared failed.
#: Four orders of magnitude below what the stiffest valid run needs (the FEM's element
#: modes of ~3 kHz, resolved by ~1e-5 s steps where an explicit method is forced on it);
#: a collapse to it means a non-finite derivative or a discontinuity the solver cannot
#: pass.
DT_MIN = 1e-9

#: The PI step-size controller's coefficients (diffrax's ``pcoeff``, ``icoeff``; Soederlind's
#: PI control). A turbulent field, linear in time between its frames, has a kink at every
#: frame that the steps straddle: an I controller (0, 1) overshoots after each and has its
#: next step rejected. Measured on a 200 s class A run at 15 m/s with the load-case
#: tolerances: (0, 1) 2974 steps, 723 rejected; (0.3, 0.3) 2596, 183 rejected; (0.4, 0.3)
#: 2611; (0.2, 0.5) 2641; (0, 0.7) 2720 (``benchmarks/bench_tolerance.py`` checks the
#: statistics at these).
STEP_PCOEFF, STEP_ICOEFF = 0.3, 0.3


class RunStatus(enum.IntEnum):
    """How a run ended (``Simulation.status`` holds the code; ``RunStatus(code).message``
    says it in a sentence).

    Attributes:
        successful: reached the final time.
        non_finite_state: the state became non-finite (NaN or inf).
        non_finite_derivative: the time derivative of the state is not finite.
        step_size_collapse: the step size collapsed below :data:`DT_MIN` with a finite
            derivative (a discontinuity, or a stiff system under an explicit solver).
        max_steps: the solver used up ``max_steps``.
    """

    successful = 0
    non_finite_state = 1
    non_finite_derivative = 2
    step_size_collapse = 3
    max_steps = 4

    @property
    def message(self) -> str:
        """What the status means, in a sentence."""
        return _RUN_MESSAGES[self]


_RUN_MESSAGES = {
    RunStatus.successful: "reached the final time",
    RunStatus.non_finite_state: "the state became non-finite (NaN or inf)",
    RunStatus.non_finite_derivative: "the time derivative of the state is not finite (NaN or inf)",
    RunStatus.step_size_collapse: (
        f"the step size collapsed below {DT_MIN:g} s with a finite derivative (a discontinuity, or a stiff "
        "system under an explicit solver)"),
    RunStatus.max_steps: "the solver used up max_steps",
}


class Simulation(eqx.Module):
    """A finished run: the saved states and the loads at those times.

    Attributes:
        ts: output times, s, shape (n,).
        states: :class:`SystemState` with a leading time axis (inf after ``t_end`` if the
            run failed, as diffrax fills unreached save times).
        loads: :class:`Loads` with a leading time axis.
        stats: diffrax statistics (``num_steps``, ``num_accepted_steps``, ...).
        result: diffrax result code.
        status: :class:`RunStatus` code (int array; a leading batch axis in a sweep).
        t_end: the last time the run reached, s (``ts[-1]`` if successful).
        last_step: the size of the last step tried, s (how far the step size had shrunk).
        y_end: the last accepted state (at ``t_end``).
        y_break: with a blade break during the run, the state just before it (at the
            break time; the energy the lost part takes away is computed from it), else
            None.
    """

    ts: Float[Array, " n"]
    states: SystemState
    loads: Loads
    stats: dict
    result: diffrax.RESULTS
    status: Int[Array, ""]
    t_end: Float[Array, ""]
    last_step: Float[Array, ""]
    y_end: SystemState
    y_break: SystemState | None = None

    @property
    def successful(self):
        """Whether the run reached its final time (bool array in a batch)."""
        return self.status == RunStatus.successful

    def messages(self) -> list[str]:
        """A summary of each run: status, time reached, steps.

        Returns:
            One line per run (a single run gives a list of one).
        """
        status = np.atleast_1d(np.asarray(self.status))
        t_end, dt = np.atleast_1d(np.asarray(self.t_end)), np.atleast_1d(np.asarray(self.last_step))
        steps = np.atleast_1d(np.asarray(self.stats["num_steps"]))
        t_final = float(np.asarray(self.ts).reshape(-1, np.shape(self.ts)[-1])[0, -1])
        out = []
        for i, code in enumerate(status):
            s = RunStatus(int(code))
            if s == RunStatus.successful:
                out.append(f"{s.message} ({t_final:g} s, {int(steps[i])} steps)")
            else:
                out.append(f"stopped at t = {t_end[i]:.6g} s of {t_final:g} s after {int(steps[i])} steps "
                           f"(last step {dt[i]:.3g} s): {s.message}")
        return out


class _RecordingPID(diffrax.PIDController):
    """diffrax's PID controller, also carrying in its state (read back through
    ``SaveAt(controller_state=True)``) the last step tried ``(t0, t1)`` and the last
    accepted time and state."""

    def init(self, terms, t0, t1, y0, dt0, args, func, error_order):
        t1_next, inner = super().init(terms, t0, t1, y0, dt0, args, func, error_order)
        t0 = jnp.asarray(t0, float)
        return t1_next, (inner, (t0, jnp.asarray(t1_next, float)), t0, y0)

    def adapt_step_size(self, t0, t1, y0, y1_candidate, args, y_error, error_order, controller_state):
        inner = controller_state[0]
        keep, next_t0, next_t1, jump, inner, result = super().adapt_step_size(
            t0, t1, y0, y1_candidate, args, y_error, error_order, inner)
        y = jax.tree_util.tree_map(lambda a, b: jnp.where(keep, a, b), y1_candidate, y0)
        t = jnp.where(keep, t1, t0)
        return keep, next_t0, next_t1, jump, (inner, (jnp.asarray(t0, float), jnp.asarray(t1, float)), t, y), result


class SolveSettings(eqx.Module):
    """How to integrate: the solver and its controls.

    The tolerances and ``dt0`` are traced, so new values do not recompile.

    Attributes:
        solver: a diffrax solver.
        rtol: relative tolerance of the PID controller.
        atol: absolute tolerance of the PID controller.
        dt0: first step (or the constant step with ``fixed_step``), s.
        max_steps: step limit (static).
        fixed_step: constant steps of ``dt0`` instead of the PID controller (static).
        progress: a tqdm progress bar (static).
        adjoint: diffrax adjoint for gradients.
    """

    solver: diffrax.AbstractSolver
    rtol: Float[Array, ""]
    atol: Float[Array, ""]
    dt0: Float[Array, ""]
    max_steps: int = eqx.field(static=True)
    fixed_step: bool = eqx.field(static=True, default=False)
    progress: bool = eqx.field(static=True, default=False)
    adjoint: diffrax.AbstractAdjoint = diffrax.RecursiveCheckpointAdjoint()


#: A blade mode above this frequency makes the system stiff for an explicit solver: its
#: stability limit (|lambda h| < ~3.5 for Tsit5, h < 3.5 / (2 pi f) = 11 ms at 50 Hz) then
#: falls below the ~10-20 ms steps that accuracy asks for. The default reduced model's
#: highest mode is ~4 Hz (4 flap + 4 edge: 26 Hz), the full FEM's element modes 2-3 kHz.
STIFF_FREQUENCY_HZ = 50.0


def highest_frequency_hz(system: RotorSystem) -> float | None:
    r"""The highest natural frequency of the blades' generalized coordinates at rest.

    $\max \sqrt{\operatorname{eig}(M^{-1} K)} / 2\pi$ over the blades.

    Args:
        system: the system.

    Returns:
        The frequency, Hz, or None when the structure is not concrete (traced).
    """
    blades = system.structure.blades
    if not check.is_concrete((blades.mass, blades.stiffness)):
        return None
    lam = [np.max(np.real(np.linalg.eigvals(np.linalg.solve(m, k))))
           for m, k in zip(np.asarray(blades.mass), np.asarray(blades.stiffness))]
    return float(np.sqrt(max(max(lam), 0.0)) / (2 * np.pi))


def default_solver(system: RotorSystem):
    """The solver for the structure's stiffness (module docstring).

    ``diffrax.Tsit5`` when every blade mode is below :data:`STIFF_FREQUENCY_HZ` (modal
    models), else the Rosenbrock-W method ROS34PW2 with the structural Jacobian (the full
    FEM, or any model with stiff modes). A traced structure counts as stiff above 12
    coordinates per blade.

    Args:
        system: the system.

    Returns:
        The diffrax solver.
    """
    f = highest_frequency_hz(system)
    stiff = system.n_dof > 12 if f is None else f > STIFF_FREQUENCY_HZ
    return RosenbrockW(jacobian=StructuralJacobian()) if stiff else diffrax.Tsit5()


def initial_state(system: RotorSystem, rotor_speed, azimuth=0.0) -> SystemState:
    r"""The initial state: undeflected blades at rest relative to the rotor.

    OpenFAST's default initial condition. With ``system.inflow_model == "gdw"`` the wake
    states start at the equilibrium of the steady BEMT loads at $t = 0$ (thesis Fig. 2.5,
    :func:`jaxrotor.aero.gdw.initial_states`). With the two-way DC generator
    (``system.dc_generator.coupled``) the current starts at its reference
    $I_{ref}(N \Omega_0)$ (:func:`jaxrotor.control.current_reference`; zero lag): the
    current loop settled, the generator torque the torque law's. With a closed-loop
    controller (``system.controller``) its states start settled at the initial speed and
    the schedule's initial pitch (:meth:`jaxrotor.control.ControllerState.settled`; a wind
    estimate at the hub wind at $t = 0$, :func:`hub_wind`).

    Args:
        system: the system.
        rotor_speed: rad/s.
        azimuth: rad.

    Returns:
        The :class:`SystemState`.

    Raises:
        InputError: a non-finite rotor speed or azimuth.
    """
    for name, v in (("rotor_speed", rotor_speed), ("azimuth", azimuth)):
        if check.is_concrete(v) and not np.all(np.isfinite(np.asarray(v, float))):
            raise check.InputError(f"initial_state.{name}: must be finite, got {v!r}")
    inflow = None
    if system.inflow_model == "gdw":
        psi, u, u_t = section_wind(system, jnp.asarray(0.0), jnp.asarray(azimuth, float))
        vy = jnp.asarray(rotor_speed, float) * jnp.broadcast_to(system.radius, u.shape) + u_t
        inflow = jax.jit(gdw.initial_states, static_argnames="options")(
            system.turbine, u, vy, system.pitch.blade_pitch(0.0), psi, rotor_speed=jnp.asarray(rotor_speed, float),
            wind_normal=jnp.mean(u), options=system.gdw_options, bem_options=system.bem_options)
    dc = system.dc_generator
    lag = jnp.zeros(()) if dc is not None and dc.coupled else None
    control = None
    if system.controller is not None:
        n_gear = system.turbine.drivetrain.gearbox_ratio
        wind = hub_wind(system, 0.0) if needs_wind_estimate(system.controller) else None
        control = ControllerState.settled(n_gear * jnp.asarray(rotor_speed, float), system.pitch.pitch[0],
                                          system.controller, wind)
    return SystemState.at_rest(system.n_blades, system.n_dof, rotor_speed, azimuth, inflow=inflow, current_lag=lag,
                               control=control)


def loads_at(system: RotorSystem | PreparedSystem, ts, states: SystemState) -> Loads:
    """The :class:`Loads` at every saved time.

    One :func:`evaluate` per time in a ``lax.map`` (a loop): half the time of one vmapped
    evaluation of all of them on CPU (measured, 200 s at 0.05 s: 277 against 585 us per time;
    the vmapped BEM root find runs every time's sections for as many iterations as the
    slowest needs, over arrays that leave the cache).

    Args:
        system: the system.
        ts: the times, s, shape (n,).
        states: the :class:`SystemState` at those times (leading axis n).

    Returns:
        The :class:`Loads` with a leading time axis.
    """
    prepared = prepare(system)
    return jax.lax.map(lambda ty: evaluate(prepared, ty[0], ty[1])[1], (ts, states))


IMEX_SOLVERS = (diffrax.KenCarp3, diffrax.KenCarp4, diffrax.KenCarp5)


def _all_finite(tree) -> Array:
    return jnp.all(jnp.array([jnp.all(jnp.isfinite(x)) for x in jax.tree_util.tree_leaves(tree)]))


def _non_finite_state(t, y, args, **kwargs):
    return ~_all_finite(y)


class Run(eqx.Module):
    """The raw outcome of one :func:`solve`, from which :func:`simulate` and
    :func:`jaxrotor.sweeps.sweep` make their :class:`Simulation`.

    Attributes:
        ys: :class:`SystemState` at the save times, with a leading time axis (inf after
            ``t_end`` if the run failed).
        y_end: the last accepted state.
        t_end: the last time the run reached, s.
        last_step: the size of the last step tried, s.
        status: :class:`RunStatus` code.
        stats: diffrax statistics.
        result: diffrax result code.
    """

    ys: SystemState
    y_end: SystemState
    t_end: Float[Array, ""]
    last_step: Float[Array, ""]
    status: Int[Array, ""]
    stats: dict
    result: diffrax.RESULTS


def solve(system: RotorSystem, y0: SystemState, t0, t1, ts, settings: SolveSettings) -> Run:
    """One diffrax solve, with the status of the end.

    The system is prepared here, inside the traced computation (:func:`prepare`). An
    IMEX solver (``diffrax.KenCarp3/4/5``) gets the loads as its explicit term and the
    structure as its implicit term.

    Args:
        system: the system.
        y0: the initial :class:`SystemState`.
        t0: start time, s.
        t1: end time, s.
        ts: save times, s, shape (n,).
        settings: the :class:`SolveSettings`.

    Returns:
        The :class:`Run` (a step-size collapse not yet told apart from a non-finite
        derivative: :func:`refine_status`).
    """
    prepared = prepare(system)
    if isinstance(settings.solver, IMEX_SOLVERS):
        # explicit: the loads (BEM); implicit: the stiff structure (its Jacobian is cheap)
        term = diffrax.MultiTerm(diffrax.ODETerm(load_field), diffrax.ODETerm(structural_field))
    else:
        term = diffrax.ODETerm(vector_field)
    if settings.fixed_step:
        controller = diffrax.ConstantStepSize()
    else:
        controller = _RecordingPID(rtol=settings.rtol, atol=settings.atol, pcoeff=STEP_PCOEFF, icoeff=STEP_ICOEFF,
                                   dtmin=DT_MIN, force_dtmin=False)
    sol = diffrax.diffeqsolve(
        term,
        settings.solver,
        t0,
        t1,
        settings.dt0,
        y0,
        args=prepared,
        saveat=diffrax.SaveAt(subs=(diffrax.SubSaveAt(ts=ts), diffrax.SubSaveAt(t1=True)),
                              controller_state=not settings.fixed_step),
        stepsize_controller=controller,
        max_steps=settings.max_steps,
        throw=False,
        event=diffrax.Event(_non_finite_state),
        progress_meter=diffrax.TqdmProgressMeter() if settings.progress else diffrax.NoProgressMeter(),
        adjoint=settings.adjoint,
    )
    ys, (t_last, y_last) = sol.ys[0], (sol.ts[1][-1], jax.tree_util.tree_map(lambda v: v[-1], sol.ys[1]))
    if settings.fixed_step:
        t_end, y_end = t_last, y_last
        tried = (t_end - settings.dt0, t_end)
    else:
        _, tried, t_end, y_end = sol.controller_state
    last_step = tried[1] - tried[0]
    t_end = jnp.where(sol.result == diffrax.RESULTS.successful, t1, t_end)
    R = diffrax.RESULTS
    # a step-size collapse is told apart from a non-finite derivative afterwards, on the
    # failure path only (refine_status): that costs no compilation in a healthy run
    status = jnp.select(
        [sol.result == R.successful, sol.result == R.event_occurred, sol.result == R.dt_min_reached],
        [RunStatus.successful, RunStatus.non_finite_state, RunStatus.step_size_collapse],
        RunStatus.max_steps,
    )
    return Run(ys=ys, y_end=y_end, t_end=t_end, last_step=jnp.asarray(last_step, float), status=status,
                stats=dict(sol.stats), result=sol.result)


def refine_status(system: RotorSystem | PreparedSystem, status, t_end, last_step, y_end):
    """A run's status with a step-size collapse told apart from a non-finite derivative.

    The failing steps evaluated the field within the step last tried, so the derivative is
    checked at ``t_end``, half a step and a step beyond (Python, on the failure path only;
    one compiled evaluation).

    Args:
        system: the system.
        status: the :class:`RunStatus` code from :func:`solve` (concrete).
        t_end: the last time reached, s.
        last_step: the last step tried, s.
        y_end: the last accepted state.

    Returns:
        The status, ``non_finite_derivative`` where the collapse came from one.
    """
    if int(status) != RunStatus.step_size_collapse:
        return status
    field = eqx.filter_jit(lambda tt, y: _all_finite(vector_field(tt, y, prepare(system))))
    t, dt = float(t_end), float(last_step)
    finite = all(bool(field(jnp.asarray(tt), y_end)) for tt in (t, t + 0.5 * dt, t + dt))
    return jnp.asarray(RunStatus.step_size_collapse if finite else RunStatus.non_finite_derivative)


def save_times(t0, t_final, dt_save, dt0=1e-3, max_steps=1, owner="simulate") -> np.ndarray:
    """The output times ``t0, t0 + dt_save, ...`` up to ``t_final``, after checking the
    time arguments.

    The last time never exceeds ``t_final``: ``t0 + k dt_save`` can round past it (0.05 x 6
    = 0.30000000000000004 > 0.3), and diffrax rejects save times beyond the end; such a last
    time is set to ``t_final`` itself.

    Args:
        t0: start time, s.
        t_final: end time, s, > ``t0``.
        dt_save: output interval, s, > 0.
        dt0: first step, s, > 0 (checked only).
        max_steps: step limit, a positive integer (checked only).
        owner: the function named in messages.

    Returns:
        The times, s.

    Raises:
        InputError: a time argument not finite or out of range (the message names the
            argument and the value).
    """
    for name, v in (("t_final", t_final), ("dt_save", dt_save), ("dt0", dt0)):
        if check.is_concrete(v) and not np.isfinite(float(v)):
            raise check.InputError(f"{owner}.{name}: must be finite, got {v!r}")
    if check.is_concrete((t0, t_final)) and not float(t_final) > float(t0):
        raise check.InputError(f"{owner}.t_final: must be > t0 = {t0!r} s, got {t_final!r}")
    if check.is_concrete(dt_save) and not float(dt_save) > 0:
        raise check.InputError(f"{owner}.dt_save: must be > 0 s, got {dt_save!r}")
    if check.is_concrete(dt0) and not float(dt0) > 0:
        raise check.InputError(f"{owner}.dt0: must be > 0 s, got {dt0!r}")
    if not isinstance(max_steps, int) or max_steps < 1:
        raise check.InputError(f"{owner}.max_steps: must be a positive integer, got {max_steps!r}")
    t0, t_final, dt_save = float(t0), float(t_final), float(dt_save)
    n_save = int(np.floor((t_final - t0) / dt_save + 1e-9)) + 1
    return np.minimum(t0 + dt_save * np.arange(n_save), t_final)


def check_inputs(system: RotorSystem, y0: SystemState, owner: str = "simulate") -> None:
    """Check that every array of the system and of the initial state is finite.

    Checked in Python, before anything is compiled.

    Args:
        system: the system.
        y0: the initial state.
        owner: the function named in messages.

    Raises:
        InputError: a non-finite entry (the message names the first by its path, e.g.
            ``system.pitch.pitch[0]``).
    """
    for name, tree in (("system", system), ("y0", y0)):
        bad = check.first_non_finite(tree)
        if bad is not None:
            path, value = bad
            raise check.InputError(f"{owner}: {name}{path} must be finite, got {value!r}")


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
    """Integrate the system from ``t0`` to ``t_final``, saving every ``dt_save``.

    Pure and differentiable (``jax.grad`` through ``adjoint``); works under ``vmap`` over any
    array in ``system`` or ``y0`` when ``check_result=False`` (the outcome is then in
    ``Simulation.status``).

    Step control: adaptive PID with ``rtol``/``atol`` (default), or ``fixed_step`` (s): a
    constant step, which makes the discrete solution a smooth function of the parameters
    (for gradient checks against finite differences, and for real-time-like runs).

    Args:
        system: the :class:`RotorSystem`.
        t_final: end time, s.
        y0: initial :class:`SystemState` (e.g. :func:`initial_state`).
        t0: start time, s.
        dt_save: output interval, s.
        solver: a diffrax solver (default :func:`default_solver`).
        rtol: relative tolerance of the step control.
        atol: absolute tolerance of the step control.
        dt0: first step, s.
        max_steps: step limit.
        progress: show a tqdm progress bar.
        adjoint: diffrax adjoint.
        check_result: raise on failure (else report it in ``status``).
        fixed_step: constant step size, s (None: adaptive).

    Returns:
        :class:`Simulation`.

    Raises:
        InputError: bad times, or a non-finite entry in ``system`` or ``y0`` (named).
        SimulationError: (``check_result``) the run did not reach ``t_final``; the message
            gives the time reached, the steps taken and the last step size, the state
            components that were not finite and the likely cause (:func:`explain_failure`).
    """
    ts = save_times(t0, t_final, dt_save, dt0 if fixed_step is None else fixed_step, max_steps)
    check_inputs(system, y0)
    settings = dict(rtol=jnp.asarray(rtol, float), atol=jnp.asarray(atol, float),
                    dt0=jnp.asarray(dt0 if fixed_step is None else fixed_step, float), max_steps=max_steps,
                    fixed_step=fixed_step is not None, progress=progress, adjoint=adjoint)
    runs, y_start, y_break = [], y0, None
    for seg, s0, s1, seg_ts in _segments(system, float(t0), float(t_final), ts):
        seg_solver = default_solver(seg) if solver is None else solver
        if runs and y_break is None:  # just after the break: the broken blade's coordinates mapped
            y_break, y_start = y_start, break_state(system, y_start)
        if runs and check.is_concrete(runs[-1][1].status) and int(runs[-1][1].status) != RunStatus.successful:
            runs.append((seg, None, seg_ts, seg_solver))  # not reached
            continue
        # the end times traced: runs with as many save times share one compilation;
        # prepared in a compilation of its own, shared by every solve of a system of this shape
        prepared = _prepare_jit(seg)
        run = _solve_jit(prepared, y_start, jnp.asarray(s0), jnp.asarray(s1), jnp.asarray(seg_ts),
                         SolveSettings(solver=seg_solver, **settings))
        status = run.status
        if check.is_concrete(status):
            status = refine_status(seg, status, run.t_end, run.last_step, run.y_end)
        run = eqx.tree_at(lambda r: r.status, run, status)
        runs.append((seg, run, seg_ts, seg_solver, prepared))
        y_start = run.y_end
    sim = _join(runs, y_break)
    if check_result and check.is_concrete(sim.status) and int(sim.status) != RunStatus.successful:
        seg, _, _, seg_solver, *_ = [r for r in runs if r[1] is not None][-1]
        raise SimulationError(explain_failure(seg, sim, solver_name=type(seg_solver).__name__,
                                              max_steps=max_steps))
    return sim


def _segments(system: RotorSystem, t0: float, t_final: float, ts: np.ndarray):
    """The pieces of a run: ``(system, t_start, t_end, save_times)``; two around a blade
    break (the save time at the break, if any, before it)."""
    brk = system.blade_break
    if brk is None:
        return [(system, t0, t_final, ts)]
    tb = brk.fault.time
    if tb <= t0:  # broken from the start: y0 is a state of the broken system
        return [(after_break(system), t0, t_final, ts)]
    if tb >= t_final:
        return [(before_break(system), t0, t_final, ts)]
    return [(before_break(system), t0, tb, ts[ts <= tb]), (after_break(system), tb, t_final, ts[ts > tb])]


def break_state(system: RotorSystem, state: SystemState) -> SystemState:
    r"""The state just after the system's blade break from the state just before it.

    The broken blade's coordinates and rates are mapped by the break's $T$
    (:mod:`jaxrotor.structure` ``BrokenBlade``: the kept part's displacements and
    velocities are continuous); everything else is unchanged.

    Args:
        system: a system with a ``blade_break``.
        state: the :class:`SystemState` just before the break.

    Returns:
        The :class:`SystemState` just after it.
    """
    brk = system.blade_break
    b, t_map = brk.fault.blade, brk.state_map
    return eqx.tree_at(lambda y: (y.q, y.qdot), state,
                       (state.q.at[b].set(t_map @ state.q[b]), state.qdot.at[b].set(t_map @ state.qdot[b])))


def _join(runs, y_break) -> Simulation:
    """One :class:`Simulation` from the runs of the segments (unreached ones filled with inf,
    as diffrax fills unreached save times)."""
    done = [r for r in runs if r[1] is not None]
    ys, loads = [], []
    for seg, run, seg_ts, *rest in runs:
        if run is None:
            last = done[-1][1]
            states = jax.tree_util.tree_map(lambda a: jnp.full((len(seg_ts),) + a.shape, jnp.inf), last.y_end)
            prepared = _prepare_jit(seg)
        else:
            states, prepared = run.ys, rest[1]
        ys.append(states)
        loads.append(_loads_jit(prepared, jnp.asarray(seg_ts), states))
    cat = lambda *a: jnp.concatenate(a) if len(a) > 1 else a[0]
    last = done[-1][1]
    stats = {k: sum(r[1].stats[k] for r in done) if k.startswith("num_") else last.stats[k] for k in last.stats}
    status = last.status
    return Simulation(ts=jnp.asarray(np.concatenate([r[2] for r in runs])), states=jax.tree_util.tree_map(cat, *ys),
                      loads=jax.tree_util.tree_map(cat, *loads), stats=stats, result=last.result, status=status,
                      t_end=last.t_end, last_step=last.last_step, y_end=last.y_end, y_break=y_break)


def _component_names(state: SystemState, bad: SystemState) -> list[str]:
    """Human names of the non-finite entries of ``state`` (``bad``: the mask), 1-based blades."""
    names = []
    if bool(bad.azimuth):
        names.append(f"azimuth ({float(state.azimuth)!r} rad)")
    if bool(bad.rotor_speed):
        names.append(f"rotor speed ({float(state.rotor_speed)!r} rad/s)")
    for field, what in (("q", "deflection"), ("qdot", "deflection rate")):
        mask = np.asarray(getattr(bad, field))
        for b in range(mask.shape[0]):
            ks = np.flatnonzero(mask[b])
            if ks.size == mask.shape[1]:
                names.append(f"blade {b + 1} {what} (all {ks.size} coordinates)")
            elif ks.size:
                names.append(f"blade {b + 1} {what} (coordinate {', '.join(str(k + 1) for k in ks)} "
                             f"of {mask.shape[1]})")
    if state.inflow is not None and bool(np.any(np.asarray(bad.inflow))):
        names.append("wake states")
    if state.current_lag is not None and bool(np.any(np.asarray(bad.current_lag))):
        names.append(f"generator current lag ({float(state.current_lag)!r} A)")
    if len(names) > 4:
        names = names[:3] + [f"and {len(names) - 3} more"]
    return names


def _not_finite(tree) -> SystemState:
    return jax.tree_util.tree_map(lambda v: ~np.isfinite(np.asarray(v)), tree)


def explain_failure(system: RotorSystem, sim: Simulation, *, solver_name: str = "the",
                    max_steps: int | None = None) -> str:
    """The message of a failed run: where it stopped, what was not finite, the likely cause.

    The causes are checked in the order the right-hand side computes them, at the last
    time reached and just beyond it (where the failing steps looked): the pitch schedule,
    the wind at the blade sections, the aerodynamic loads, the generator torque, the state
    itself, and a run-away rotor (against its rated speed).

    Args:
        system: the system that was integrated.
        sim: its :class:`Simulation` (a failed one).
        solver_name: the solver's name, for the message.
        max_steps: the step limit used, for the message.

    Returns:
        The message, one line.
    """
    status = RunStatus(int(sim.status))
    y_end = sim.y_end
    t, dt = float(sim.t_end), float(sim.last_step)
    steps = {k: int(v) for k, v in sim.stats.items()}
    head = (f"simulate: the {solver_name} integration stopped at t = {t:.6g} s of {float(sim.ts[-1]):g} s after "
            f"{steps.get('num_steps', 0)} steps ({steps.get('num_accepted_steps', 0)} accepted, "
            f"{steps.get('num_rejected_steps', 0)} rejected; last step size {dt:.3g} s): {status.message}")
    causes = []
    state_names = _component_names(y_end, _not_finite(y_end))
    for tt in dict.fromkeys((t, t + 0.5 * dt, t + dt)):  # the last time reached, then within the step tried
        at = f"at t = {tt:.9g} s"
        pitch = float(system.pitch(jnp.asarray(tt)))
        if not np.isfinite(pitch):
            causes.append(f"the pitch schedule gives {pitch!r} {at}")
            break
        _, wind, in_plane = jax.jit(section_wind)(system, jnp.asarray(tt), jnp.nan_to_num(y_end.azimuth))
        if not (np.all(np.isfinite(np.asarray(wind))) and np.all(np.isfinite(np.asarray(in_plane)))):
            causes.append(f"the wind field gives a non-finite speed {at}")
            break
        if state_names:
            break
        deriv, loads = evaluate(system, jnp.asarray(tt), y_end)
        sec_bad = ~(np.isfinite(np.asarray(loads.normal_load)) & np.isfinite(np.asarray(loads.tangential_load)))
        if sec_bad.any():
            b, i = (int(x[0]) for x in np.nonzero(sec_bad))
            causes.append(f"the aerodynamic load of blade {b + 1}, section {i + 1} is not finite {at}")
        if not np.isfinite(float(loads.generator_torque)):
            causes.append(f"the generator torque is not finite {at}")
        names = _component_names(deriv, _not_finite(deriv))
        if names:
            causes.append(f"the derivative is not finite {at} in: " + "; ".join(names))
            break
    if state_names:
        causes.append("non-finite state: " + "; ".join(state_names))
    if np.isfinite(float(y_end.rotor_speed)) and system.turbine.controller is not None:
        rated = float(system.turbine.controller.rated_generator_speed / system.turbine.drivetrain.gearbox_ratio)
        ratio = abs(float(y_end.rotor_speed)) / rated
        if ratio > 2.0:
            causes.append(f"the rotor has run away: {abs(float(y_end.rotor_speed)) * 30 / np.pi:.4g} rpm, "
                          f"{ratio:.3g} x rated")
    if not causes and status == RunStatus.step_size_collapse:
        causes.append("the right-hand side is finite: a stiff system under an explicit solver (use the default "
                      "solver) or a discontinuous input")
    if not causes and status == RunStatus.max_steps:
        done = (t - float(sim.ts[0])) / max(float(sim.ts[-1]) - float(sim.ts[0]), 1e-300)
        need = steps.get("num_steps", 0) / max(done, 1e-12)
        causes.append(f"at this rate the run needs about {need:.3g} steps: raise max_steps (max_steps={max_steps} now), "
                      "loosen rtol/atol, or for the full FEM keep the default stiff solver (RosenbrockW)")
    return head + ". Likely cause: " + "; ".join(causes or ["unknown"]) + "."


_prepare_jit = eqx.filter_jit(prepare)
_solve_jit = eqx.filter_jit(solve)
_loads_jit = eqx.filter_jit(loads_at)
