"""The identification's forward model: the faulted system's simulated signals at the fitted
times, the noise-normalised residual and its Jacobian by forward mode through ``diffrax``
(one compilation per fault kind and problem shape)."""

from __future__ import annotations

import diffrax
import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ..system import RotorSystem, build_system, loads_at, prepare, vector_field
from ..wind import ShiftedWind
from ._fault_models import FaultModel
from ._record import channel_values
from ._whitening import whiten

# --- the forward model --------------------------------------------------------------------------
class IdentificationProblem(eqx.Module):
    """Everything the residual needs (a pytree: arrays traced, the rest static).

    The parameter vector is flat: the fault's $x_{b,k}$ row by row (B x ``n_parameters``),
    then, with ``fit_wind``, the mean wind speed's shift, m/s."""

    system: RotorSystem
    y0: object
    t0: jax.Array
    t1: jax.Array
    ts: jax.Array
    measured: jax.Array
    noise: jax.Array
    model: FaultModel
    signals: tuple = eqx.field(static=True)
    n_flap: int = eqx.field(static=True)
    n_edge: int = eqx.field(static=True)
    n_elements: int = eqx.field(static=True)
    rtol: float = eqx.field(static=True)
    atol: float = eqx.field(static=True)
    max_steps: int = eqx.field(static=True)
    fit_wind: bool = eqx.field(static=True, default=False)
    wind_speed: float = eqx.field(static=True, default=float("nan"))
    #: the Jacobian's solves carry only the tangents a stage needs (a long refinement
    #: window), not every parameter's (one compilation for every stage of a short one)
    sparse_tangents: bool = eqx.field(static=True, default=False)
    #: with an estimated inflow: each signal's whitening filter, shape (k, p + 1), and the
    #: intact model's cost on the whitened residual (:func:`_with_residual_whitening`); else None
    whitening: jax.Array | None = None
    intact_cost: jax.Array | None = None

    @property
    def n_fault(self) -> int:
        """The fault's parameters, B x ``n_parameters``."""
        return self.model.n_blades * self.model.n_parameters

    @property
    def n_parameters(self) -> int:
        """Every parameter: the fault's, and the wind shift with ``fit_wind``."""
        return self.n_fault + int(self.fit_wind)

    @property
    def wind_index(self) -> list[int]:
        """The flat index of the wind shift (empty without ``fit_wind``)."""
        return [self.n_fault] if self.fit_wind else []


#: the largest mean-wind shift ``fit_wind`` considers, m/s: the shift is
#: $W \tanh(u / W)$ of its parameter $u$ (slope 1 at 0), so that a trial step of the solver
#: cannot reverse the wind
MAX_WIND_SHIFT = 5.0

#: the forward solves of the identification stop after this many steps per simulated second
#: (a steady 12 m/s run takes about 12 per second; a trial point with an extreme magnitude,
#: whose blade the adaptive step resolves with tiny steps, is rejected instead of running
#: for minutes through every tangent)
MAX_STEPS_PER_SECOND = 400


def wind_shift(u):
    """The mean-wind shift of the parameter $u$, m/s (:data:`MAX_WIND_SHIFT`)."""
    return MAX_WIND_SHIFT * jnp.tanh(u / MAX_WIND_SHIFT)


def _faulted(problem: IdentificationProblem, x) -> RotorSystem:
    s = problem.system
    x = jnp.ravel(x)
    model = problem.model
    built = build_system(s.turbine, wind=s.wind, pitch=s.pitch, structural_model=s.structural_model,
                         n_elements=problem.n_elements, n_flap=problem.n_flap, n_edge=problem.n_edge,
                         structure_options=s.structure.options,
                         faults=model.faults(x[:problem.n_fault].reshape(model.n_blades, model.n_parameters)))
    s = eqx.tree_at(lambda q: (q.structure, q.pitch), s, (built.structure, built.pitch))
    if problem.fit_wind:
        s = eqx.tree_at(lambda q: q.wind, s, ShiftedWind(s.wind, wind_shift(x[problem.n_fault])))
    return s


def _all_finite(tree):
    return jnp.all(jnp.stack([jnp.all(jnp.isfinite(a)) for a in jax.tree_util.tree_leaves(tree)]))


def _guarded_field(t, y, args):
    """The vector field, NaN (a rejected step) at a non-finite state, which it evaluates as
    the finite ``y_safe`` instead: the BEM's implicit derivatives raise on non-finite input,
    and a diverging trial point of the solver must only be rejected."""
    system, y_safe = args
    ok = _all_finite(y)
    y_in = jax.tree_util.tree_map(lambda a, b: jnp.where(ok, a, b), y, y_safe)
    return jax.tree_util.tree_map(lambda a: jnp.where(ok, a, jnp.nan), vector_field(t, y_in, system))


def model_signals(problem: IdentificationProblem, x):
    """The simulated signals at the fitted times for fault parameters ``x``.

    Args:
        problem: the identification problem.
        x: the parameters (:class:`IdentificationProblem`): the fault's, shape (B, n_parameters) or
            flat, then the wind shift (m/s) with ``fit_wind``.

    Returns:
        Shape (n, k), in the units of :data:`CHANNELS`.
    """
    system = prepare(_faulted(problem, x))
    sol = diffrax.diffeqsolve(
        diffrax.ODETerm(_guarded_field), diffrax.Tsit5(), problem.t0, problem.t1, 1e-3, problem.y0,
        args=(system, problem.y0),
        saveat=diffrax.SaveAt(ts=problem.ts),
        stepsize_controller=diffrax.PIDController(rtol=problem.rtol, atol=problem.atol, pcoeff=0.0, icoeff=1.0),
        max_steps=problem.max_steps, adjoint=diffrax.ForwardMode(), throw=False)
    # a solve stopped early (max_steps: an extreme trial point) leaves inf states; evaluate
    # the loads on the initial state there and give NaN signals, which the solver rejects
    leaves = jax.tree_util.tree_leaves(sol.ys)
    finite = jnp.all(jnp.stack([jnp.all(jnp.isfinite(a.reshape(a.shape[0], -1)), axis=1) for a in leaves]), axis=0)
    ys = jax.tree_util.tree_map(lambda a, a0: jnp.where(finite.reshape((-1,) + (1,) * (a.ndim - 1)), a, a0[None]),
                                sol.ys, problem.y0)
    loads = loads_at(system, problem.ts, ys)
    ctrl = problem.system.turbine.controller
    eff = ctrl.generator_efficiency if ctrl is not None else 1.0
    out = jnp.stack([channel_values(n, ys, loads, eff) for n in problem.signals], axis=1)
    return jnp.where(finite[:, None], out, jnp.nan)


def _residuals(theta, args):
    r"""Noise-normalised residuals (whitened with an estimated inflow) and the penalty rows;
    $x = m_2 \theta^2 + m_1 \theta$ (all flat, shape (P,))."""
    problem, mask_sq, mask_lin, sqrt_lam = args
    x = mask_sq * theta**2 + mask_lin * theta
    r = (model_signals(problem, x) - problem.measured) / problem.noise
    if problem.whitening is not None:
        r = whiten(r, problem.whitening)
    return jnp.concatenate([r.ravel(), sqrt_lam * mask_sq * theta])


#: tangents propagated together (vmapped) in one forward solve, the chunks one after the
#: other (``lax.map``); None: all at once (``jax.jacfwd``, the fastest).
TANGENT_CHUNK = None

#: Measured with jaxlib 0.10.2 on CPU: a forward solve with vmapped tangents can deadlock
#: XLA's CPU runtime when the process may use more than one CPU (the main thread waits in
#: ``CpuPjRtRawLoadedExecutable::Execute`` with every worker idle: 3 of 3 runs of a 45-tangent
#: Jacobian on 2 CPUs hung on their first or second execution, with or without async
#: dispatch, Eigen threading or XNNPACK; pinned to one CPU, 3 of 3 ran, 0.15 s warm for 1 s
#: simulated). :func:`identify` warns when the process may use more than one CPU.
SINGLE_CPU_NOTE = ("XLA's CPU runtime (jaxlib 0.10.2) can deadlock on the vmapped forward-mode solves of identify "
                   "when the process may use more than one CPU: pin it to one before JAX starts (taskset -c 0 "
                   "python ..., or os.sched_setaffinity(0, {0}) before importing jax)")


def value_and_jacobian(theta, args, chunk: int = TANGENT_CHUNK, columns=None):
    """``(r, J)``: the residuals and their Jacobian by forward mode (``jax.jvp`` through
    ``diffrax``: the residual is 10-40 times longer than the parameter vector, so reverse
    mode would need that many more solves). One compilation per fault kind and problem
    shape serves every stage, the Fisher information and the benchmark (every argument is
    an array: new values do not recompile).

    Args:
        theta: the parameters, shape (P,) (or any shape of P elements).
        args: ``(problem, mask_sq, mask_lin, sqrt_lam)`` (:func:`_residuals`; the masks
            of theta's shape).
        chunk: tangents vmapped together (:data:`TANGENT_CHUNK`).
        columns: the flat indices of the columns a stage needs; on a problem with
            ``sparse_tangents`` only these are computed (the others are zero).

    Returns:
        ``(r, J)`` as numpy arrays, shapes (N,), (N, P).
    """
    problem, mask_sq, mask_lin, sqrt_lam = args
    flat = lambda v: jnp.ravel(jnp.asarray(v, float))  # noqa: E731
    n = int(np.size(theta))
    cols = np.arange(n) if columns is None or not problem.sparse_tangents else np.unique(np.asarray(columns, int))
    try:
        r, jac_cols = _value_and_jacobian_jit(flat(theta), (problem, flat(mask_sq), flat(mask_lin),
                                                            jnp.asarray(sqrt_lam, float)),
                                              jnp.asarray(np.eye(n)[cols]), chunk)
    except eqx.EquinoxRuntimeError:
        # a trial point whose derivatives are not finite (a solver inside the model met a
        # non-finite input): no residual, which Levenberg-Marquardt rejects like a NaN one
        rows = int(problem.measured.size) + n
        return np.full(rows, np.nan), np.zeros((rows, n))
    jac = np.zeros((len(r), n))
    jac[:, cols] = np.asarray(jac_cols)
    return np.asarray(r), jac


@eqx.filter_jit
def _value_and_jacobian_jit(theta, args, basis, chunk):
    """The residuals and their derivatives along the rows of ``basis`` (k, P): shapes
    (N,), (N, k)."""
    k, n = basis.shape
    chunk = k if chunk is None else min(chunk, k)
    n_chunks = -(-k // chunk)
    basis = jnp.concatenate([basis, jnp.zeros((n_chunks * chunk - k, n))]).reshape(n_chunks, chunk, n)
    fun = lambda th: _residuals(th, args)  # noqa: E731
    r, cols = jax.lax.map(lambda vs: jax.vmap(lambda v: jax.jvp(fun, (theta,), (v,)), out_axes=(None, 0))(vs),
                          basis)
    return r[0], cols.reshape(n_chunks * chunk, -1)[:k].T
