r"""Wind fields: the longitudinal wind speed $u(t, y, z)$ seen in the rotor plane.

Coordinates (SI), as OpenFAST InflowWind: $t$ time (s); $y$ lateral position (m,
positive to the left looking downwind, 0 on the tower axis); $z$ height above ground
(m). $x$ (m, downwind) only enters :class:`TurbulentField` through frozen-turbulence
advection. Every field is an ``equinox.Module`` pytree and every method is a pure
function of its arguments: it works under ``jit``, ``vmap`` and ``grad`` and broadcasts
``t``, ``y``, ``z`` against each other (NumPy rules), returning arrays of the broadcast
shape.

Fields:

- :class:`SteadyWind`: $u = U$.
- :class:`WindTimeSeries`: hub-height uniform wind, linear interpolation in time
  (InflowWind ``WindType = 2`` without direction, shear or gust columns), with ``step``
  and ``ramp`` constructors.
- :class:`PowerLawShear`: a vertical power-law profile on top of another field
  (thesis Eq. 4.1, ch. 4.7): $u(z) = u_{hub} (z / z_{hub})^\alpha$.
- :class:`TurbulentField`: a full field on a $y$-$z$ grid over time, frozen
  turbulence advected at the mean speed (InflowWind grid fields, ``WindType = 3``).

Bad input raises :class:`jaxrotor.InputError` naming the field and the value when a field
is built from concrete numbers; a field rebuilt from tracers (inside ``jit``/``vmap``) is
guarded with ``equinox.error_if`` where a bad value would otherwise give NaN.
"""

from __future__ import annotations

import abc

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, ArrayLike, Float

from .. import _validate as check


def _f(x):
    return jnp.asarray(x, dtype=float)


def _points(t, y, z):
    """Broadcast the query coordinates against each other, as float arrays."""
    return jnp.broadcast_arrays(_f(t), _f(y), _f(z))


def _scalar(owner: str, name: str, x) -> None:
    if np.ndim(x) != 0:
        raise check.InputError(f"{owner}.{name}: must be a scalar, got shape {np.shape(x)}")


class AbstractWindField(eqx.Module):
    """Interface of every wind field.

    Subclasses implement :meth:`velocity`; :meth:`velocity_uvw` defaults to a purely
    longitudinal wind ``(u, 0, 0)``. :meth:`velocity_uvw` also takes the downwind position
    ``x`` (m, from the tower axis, as InflowWind's): a field uniform in ``x`` (steady, a
    time series, a shear on one of them, as InflowWind's uniform wind) ignores it; a
    turbulent field advects its frozen turbulence (:class:`TurbulentField`).
    """

    @abc.abstractmethod
    def velocity(self, t: ArrayLike, y: ArrayLike, z: ArrayLike) -> Float[Array, "..."]:
        """Longitudinal wind speed at a time and rotor-plane point.

        Args:
            t: time, s.
            y: lateral position, m.
            z: height above ground, m (``t``, ``y``, ``z`` broadcast).

        Returns:
            $u$, m/s, the broadcast shape.
        """

    def velocity_uvw(
        self, t: ArrayLike, y: ArrayLike, z: ArrayLike, *, x: ArrayLike = 0.0
    ) -> tuple[Float[Array, "..."], Float[Array, "..."], Float[Array, "..."]]:
        """Wind velocity components: longitudinal (downwind), lateral, vertical.

        The default is ``(velocity(t, y, z), 0, 0)``, the same at every ``x``.

        Args:
            t: time, s.
            y: lateral position, m.
            z: height above ground, m (``t``, ``y``, ``z`` broadcast).
            x: downwind position from the tower axis, m (ignored here: uniform in ``x``).

        Returns:
            ``(u, v, w)``, m/s, each the broadcast shape.
        """
        del x
        u = self.velocity(t, y, z)
        zero = jnp.zeros_like(u)
        return u, zero, zero

    @abc.abstractmethod
    def mean_hub_speed(self) -> Float[Array, ""]:
        """The field's mean longitudinal wind speed at hub height, m/s, scalar: what a
        wind file's header or summary states as its mean (TurbSim's ``uhub``, InflowWind's
        ``MWS``). A run-level quantity, as AeroDyn 14 tested it once per run to decide
        whether its dynamic wake may be used (below 8 m/s it may not,
        :class:`jaxrotor.aero.GDWOptions`).
        """


# ---------------------------------------------------------------------------------------
# Uniform fields


class SteadyWind(AbstractWindField):
    """Steady uniform wind, $u(t, y, z)$ = ``speed``.

    Attributes:
        speed: wind speed, m/s, scalar, finite and >= 0.
    """

    speed: Float[Array, ""]

    def __init__(self, speed: ArrayLike):
        self.speed = _f(speed)

    def __check_init__(self):
        _scalar("SteadyWind", "speed", self.speed)
        check.nonnegative("SteadyWind", "speed", self.speed)

    def velocity(self, t, y, z):
        t, _, _ = _points(t, y, z)
        return jnp.broadcast_to(self.speed, t.shape)

    def mean_hub_speed(self):
        """``speed``, m/s."""
        return self.speed


class ShiftedWind(AbstractWindField):
    r"""A field plus a uniform longitudinal shift: $u(t, y, z) = u_\text{base}(t, y, z) +
    \Delta u$, the lateral and vertical components unchanged.

    The mean wind speed as a parameter of any field (steady, sheared, turbulent): an
    anemometer's bias, or a mean speed identified jointly with a fault
    (:func:`jaxrotor.analysis.identify`'s ``fit_wind``).

    Attributes:
        base: the field shifted.
        shift: $\Delta u$, m/s, scalar, finite.
    """

    base: AbstractWindField
    shift: Float[Array, ""]

    def __init__(self, base: AbstractWindField, shift: ArrayLike):
        self.base = base
        self.shift = _f(shift)

    def __check_init__(self):
        _scalar("ShiftedWind", "shift", self.shift)
        check.finite("ShiftedWind", "shift", self.shift)

    def velocity(self, t, y, z):
        return self.base.velocity(t, y, z) + self.shift

    def velocity_uvw(self, t, y, z, *, x=0.0):
        u, v, w = self.base.velocity_uvw(t, y, z, x=x)
        return u + self.shift, v, w

    def mean_hub_speed(self):
        """The base's mean plus ``shift``, m/s."""
        return self.base.mean_hub_speed() + self.shift


def _interp_right_continuous(t, times, values):
    """Piecewise-linear interpolation through ``(times, values)``, held constant outside
    ``[times[0], times[-1]]``. ``times`` is non-decreasing; a repeated time is a jump and
    the value at the jump instant is the one after it (right-continuous)."""
    n = times.shape[0]
    i = jnp.clip(jnp.searchsorted(times, t, side="right"), 1, n - 1)
    t0, t1 = times[i - 1], times[i]
    v0, v1 = values[i - 1], values[i]
    span = t1 - t0
    safe = jnp.where(span > 0, span, 1.0)
    w = jnp.where(span > 0, jnp.clip((t - t0) / safe, 0.0, 1.0), 1.0)
    inner = v0 + w * (v1 - v0)
    return jnp.where(t < times[0], values[0], jnp.where(t >= times[-1], values[-1], inner))


def _smoothstep(s):
    """C1 Hermite smoothstep ``3 s^2 - 2 s^3`` on ``[0, 1]``."""
    return s * s * (3.0 - 2.0 * s)


class WindTimeSeries(AbstractWindField):
    r"""Hub-height uniform wind speed from a time series (the same at every point).

    $$u(t) = U_i + \frac{t - t_i}{t_{i+1} - t_i} (U_{i+1} - U_i), \qquad t_i \le t < t_{i+1};$$

    $u = U_0$ before the first time and $U_{n-1}$ after the last (InflowWind uniform wind
    holds the end values the same way).

    A time may appear twice in a row: that is a jump (an exact step), and at the jump
    instant the later value is used (right-continuous). Exact jumps make adaptive ODE
    solvers reject steps until their step size collapses onto the discontinuity; prefer
    a smoothed step (``WindTimeSeries.step(..., rise_time > 0)``) when integrating with
    an adaptive controller, or stop the integration at the jump.

    Attributes:
        times: sample times $t_i$, s, shape (n,), n >= 2, non-decreasing, each time at
            most twice.
        speeds: wind speeds $U_i$, m/s, shape (n,), finite and >= 0.
    """

    times: Float[Array, " n"]
    speeds: Float[Array, " n"]

    def __init__(self, times: ArrayLike, speeds: ArrayLike):
        self.times = _f(times)
        self.speeds = _f(speeds)

    def __check_init__(self):
        owner = "WindTimeSeries"
        check.same_shape(owner, times=self.times, speeds=self.speeds)
        if self.times.ndim != 1 or self.times.shape[0] < 2:
            raise check.InputError(
                f"{owner}.times: must be one-dimensional with at least 2 entries, got shape "
                f"{self.times.shape} (use SteadyWind for a constant speed)"
            )
        check.finite(owner, "times", self.times)
        check.nonnegative(owner, "speeds", self.speeds)
        if check.is_concrete(self.times):
            v = np.asarray(self.times)
            d = np.diff(v)
            if (d < 0).any():
                i = int(np.flatnonzero(d < 0)[0])
                raise check.InputError(
                    f"{owner}.times: must be non-decreasing, got {v[i]!r} then {v[i + 1]!r} "
                    f"at indices {i}, {i + 1}"
                )
            triple = (d[:-1] == 0) & (d[1:] == 0)
            if triple.any():
                i = int(np.flatnonzero(triple)[0])
                raise check.InputError(
                    f"{owner}.times: a time may appear at most twice (a jump), got {v[i]!r} "
                    f"three times from index {i}"
                )

    def velocity(self, t, y, z):
        t, _, _ = _points(t, y, z)
        return _interp_right_continuous(t, self.times, self.speeds)

    def mean_hub_speed(self):
        r"""The time average over the series' span, m/s (trapezoidal, exact for the
        piecewise-linear series; a jump's zero-width segment adds nothing):
        $\frac{1}{t_{n-1} - t_0} \sum_i \frac{U_i + U_{i+1}}{2} (t_{i+1} - t_i)$; the
        mean of the speeds if the span is zero."""
        dt = jnp.diff(self.times)
        span = self.times[-1] - self.times[0]
        area = jnp.sum(0.5 * (self.speeds[1:] + self.speeds[:-1]) * dt)
        return jnp.where(span > 0, area / jnp.where(span > 0, span, 1.0), jnp.mean(self.speeds))

    @classmethod
    def step(
        cls,
        t_step: float,
        before: float,
        after: float,
        rise_time: float = 0.0,
        n_nodes: int = 9,
    ) -> "WindTimeSeries":
        r"""A wind step.

        ``rise_time = 0`` (default): an exact jump, $u$ = ``before`` for $t <$ ``t_step``
        and ``after`` from ``t_step`` on.

        ``rise_time > 0`` (a Python float): the jump is smoothed over
        $[t_{step} - t_{rise}/2,\ t_{step} + t_{rise}/2]$ by the smoothstep
        $u = u_b + (u_a - u_b)(3 s^2 - 2 s^3)$, $s = (t - t_{start})/t_{rise}$, sampled at
        ``n_nodes`` nodes and linearly interpolated (so the wind is continuous with small
        slope kinks instead of a discontinuity: adaptive ODE solvers then resolve the gust
        with a few short steps instead of failing). The half-way point stays at
        ``t_step``, so step and smoothed step carry the same momentum.

        Args:
            t_step: time of the step (its half-way point), s.
            before: wind speed $u_b$ before, m/s.
            after: wind speed $u_a$ after, m/s.
            rise_time: $t_{rise}$, s, >= 0.
            n_nodes: nodes of the smoothed step, >= 2.

        Returns:
            The :class:`WindTimeSeries`.

        Raises:
            InputError: ``rise_time`` negative or not finite, ``n_nodes`` < 2, or a speed
                negative.
        """
        if not rise_time >= 0 or not np.isfinite(rise_time):
            raise check.InputError(f"WindTimeSeries.step.rise_time: must be >= 0, got {rise_time!r}")
        if rise_time == 0:
            return cls(jnp.stack([_f(t_step), _f(t_step)]), jnp.stack([_f(before), _f(after)]))
        if n_nodes < 2:
            raise check.InputError(f"WindTimeSeries.step.n_nodes: must be >= 2, got {n_nodes!r}")
        s = jnp.linspace(0.0, 1.0, n_nodes)
        times = _f(t_step) - 0.5 * rise_time + rise_time * s
        speeds = _f(before) + (_f(after) - _f(before)) * _smoothstep(s)
        return cls(times, speeds)

    @classmethod
    def ramp(cls, t0: float, t1: float, before: float, after: float) -> "WindTimeSeries":
        """A linear ramp, held constant outside.

        Args:
            t0: start of the ramp, s.
            t1: end of the ramp, s, > ``t0``.
            before: wind speed until ``t0``, m/s.
            after: wind speed from ``t1``, m/s.

        Returns:
            The :class:`WindTimeSeries`.

        Raises:
            InputError: ``t1 <= t0``, or a speed negative.
        """
        if check.is_concrete((t0, t1)) and not float(t1) > float(t0):
            raise check.InputError(
                f"WindTimeSeries.ramp.t1: must be > t0 = {float(t0)!r}, got {float(t1)!r}"
            )
        return cls(jnp.stack([_f(t0), _f(t1)]), jnp.stack([_f(before), _f(after)]))


# ---------------------------------------------------------------------------------------
# Shear


class PowerLawShear(AbstractWindField):
    r"""Vertical power-law wind shear on top of a base field (thesis Eq. 4.1, ch. 4.7;
    IEC 61400-1 normal wind profile with $\alpha = 0.2$):

    $$u(t, y, z) = u_{base}(t, y, z_{hub}) \left(\frac{z}{z_{hub}}\right)^\alpha, \qquad z > 0,$$

    where $u_{base}(t, y, z_{hub})$ is the base field evaluated at hub height (the base's
    own height dependence, if any, is replaced by the profile). The lateral component
    $v$ of the base is scaled the same way (the power law applies to the horizontal
    wind, as in InflowWind); $w$ is taken unscaled at hub height.

    Ground: at and below $z = 0$ the profile is undefined ($\log z$); the velocity is
    set to 0 there, as InflowWind does for points at or below the ground. The branch is
    gradient-safe: $\partial u / \partial \alpha$ and $\partial u / \partial z$ are finite
    (0) below ground and $\partial u / \partial \alpha = (z/z_{hub})^\alpha \log(z/z_{hub})\, u_{hub}$
    above it.

    Attributes:
        base: the field giving the hub-height wind.
        hub_height: reference height $z_{hub}$, m, > 0.
        exponent: shear exponent $\alpha$, in [0, 1] (0: uniform).

    ??? cite "References"

        - D. Ju, "Modeling of a Wind Turbine Rotor-Blade System and its Applications",
          PhD thesis, University of Calgary, 2017, doi:10.11575/PRISM/26945.
        - IEC 61400-1, "Wind turbines - Part 1: Design requirements", 3rd ed.,
          International Electrotechnical Commission, 2005 (the normal wind profile).
    """

    base: AbstractWindField
    hub_height: Float[Array, ""]
    exponent: Float[Array, ""]

    def __init__(self, base: AbstractWindField, hub_height: ArrayLike = 84.0, exponent: ArrayLike = 0.2):
        if not isinstance(base, AbstractWindField):
            raise check.InputError(
                f"PowerLawShear.base: must be a wind field (AbstractWindField), got {type(base).__name__}"
            )
        self.base = base
        self.hub_height = _f(hub_height)
        self.exponent = _f(exponent)

    def __check_init__(self):
        owner = "PowerLawShear"
        _scalar(owner, "hub_height", self.hub_height)
        _scalar(owner, "exponent", self.exponent)
        check.positive(owner, "hub_height", self.hub_height)
        check.in_range(owner, "exponent", self.exponent, 0.0, 1.0)

    def profile(self, z: ArrayLike) -> Float[Array, "..."]:
        r"""The shear factor.

        Args:
            z: height above ground, m, any shape.

        Returns:
            $(z / z_{hub})^\alpha$ for $z > 0$, 0 for $z \le 0$; shape of ``z``.
        """
        z = _f(z)
        zh = eqx.error_if(
            self.hub_height, ~(self.hub_height > 0), "PowerLawShear.hub_height: must be > 0"
        )
        alpha = eqx.error_if(
            self.exponent,
            ~((self.exponent >= 0) & (self.exponent <= 1)),
            "PowerLawShear.exponent: must lie in [0, 1]",
        )
        above = z > 0
        z_safe = jnp.where(above, z, zh)
        return jnp.where(above, jnp.exp(alpha * jnp.log(z_safe / zh)), 0.0)

    def velocity(self, t, y, z):
        t, y, z = _points(t, y, z)
        return self.base.velocity(t, y, jnp.broadcast_to(self.hub_height, z.shape)) * self.profile(z)

    def velocity_uvw(self, t, y, z, *, x=0.0):
        t, y, z = _points(t, y, z)
        u, v, w = self.base.velocity_uvw(t, y, jnp.broadcast_to(self.hub_height, z.shape), x=x)
        p = self.profile(z)
        return u * p, v * p, w

    def mean_hub_speed(self):
        """The base's (the profile is 1 at hub height), m/s."""
        return self.base.mean_hub_speed()


# ---------------------------------------------------------------------------------------
# Full field


_OUTSIDE = ("clamp", "error")
_GRID_TOL = 1e-6  # fraction of a grid spacing tolerated outside the grid in "error" mode


def _locate(s, n: int, periodic: bool):
    """Lower index, upper index and weight of fractional grid coordinate ``s`` on
    ``0..n-1`` (clamped, or wrapped with period ``n`` when ``periodic``)."""
    if periodic:
        s = jnp.mod(s, n)
        i0 = jnp.minimum(jnp.floor(s), n - 1)
        w = s - i0
        i0 = i0.astype(int)
        return i0, jnp.where(i0 + 1 >= n, 0, i0 + 1), w
    s = jnp.clip(s, 0.0, n - 1.0)
    i0 = jnp.clip(jnp.floor(s), 0, n - 2)
    w = s - i0
    i0 = i0.astype(int)
    return i0, i0 + 1, w


class TurbulentField(AbstractWindField):
    r"""A full wind field on a regular ``y``-``z`` grid over time (TurbSim full field,
    InflowWind grid field) with Taylor's frozen-turbulence advection.

    The grid holds the total velocity (mean profile + turbulence) at $y_j = y_0 + j\,dy$
    ($j <$ ``ny``), $z_k = z_0 + k\,dz$ ($k <$ ``nz``) and file time $\tau_i = i\,dt$
    ($i <$ ``nt``). As in InflowWind, a point at downwind position $x$ at simulation time
    $t$ sees the plane that passed $x = x_{start}$ a time $(x - x_{start})/U$ earlier:

    $$\tau = t + \frac{x_{start} - x}{U}, \qquad U = \text{mean\_speed (advection speed)},$$

    and the velocity is trilinear: bilinear in $(y, z)$ on the grid cell, linear in
    $\tau$ between the two time slices.

    Time: ``periodic = True``: $\tau$ is wrapped modulo the period $n_t\, dt$ and the last
    slice interpolates back to the first (TurbSim periodic files, ID 8; fields made by
    :func:`jaxrotor.wind.generate_turbulence`, periodic by construction).
    ``periodic = False``: $\tau$ outside $[0, (n_t - 1)\, dt]$ holds the first or last
    slice (``outside = "clamp"``) or raises (``outside = "error"``).

    Space: points outside the grid rectangle take the value at the nearest grid edge
    (``outside = "clamp"``, default: constant extrapolation of the edge row/column), or
    raise an ``equinox`` runtime error (``outside = "error"``; what InflowWind does without
    tower points or its ``BoxExceedAllow`` option: it aborts with "wind array boundaries
    violated"). InflowWind's tower-point and below-grid-to-ground interpolation are not
    implemented; the clamp is the documented replacement.
    Treat such an error as fatal for the process: JAX leaves the behaviour after an
    exception raised from inside a compiled computation undefined, and with jax 0.10 on
    CPU a later computation in the same process was seen to hang.

    Attributes:
        data: velocity, m/s, shape (c, nt, ny, nz) with c = 1 (``u`` only) or 3
            (``u, v, w``), finite; nt, ny, nz >= 2.
        dt: time step of the slices, s, > 0.
        y0: first lateral grid coordinate $y_0$, m.
        dy: lateral grid spacing, m, > 0.
        z0: bottom grid height $z_0$, m.
        dz: vertical grid spacing, m, > 0.
        mean_speed: advection speed $U$, m/s, > 0 (TurbSim's ``uhub``).
        reference_height: hub (reference) height of the field, m (TurbSim ``zhub``);
            informative, written to ``.bts`` files.
        x_start: $x$ at which slice $\tau = t$ is seen at time $t$, m. Default
            (``None``): InflowWind's convention for TurbSim files, 0 for a periodic field
            and half the grid width (``(ny-1) dy / 2``) for a non-periodic one (the field
            starts half a grid width ahead of the turbine).
        periodic: static; see above.
        outside: static, ``"clamp"`` or ``"error"``; see above.

    Raises:
        InputError: a field of the wrong shape or value (``outside`` not one of its
            choices, a spacing or speed not positive, non-finite data).
    """

    data: Float[Array, "c nt ny nz"]
    dt: Float[Array, ""]
    y0: Float[Array, ""]
    dy: Float[Array, ""]
    z0: Float[Array, ""]
    dz: Float[Array, ""]
    mean_speed: Float[Array, ""]
    reference_height: Float[Array, ""]
    x_start: Float[Array, ""]
    periodic: bool = eqx.field(static=True)
    outside: str = eqx.field(static=True)

    def __init__(
        self,
        data: ArrayLike,
        dt: ArrayLike,
        y0: ArrayLike,
        dy: ArrayLike,
        z0: ArrayLike,
        dz: ArrayLike,
        mean_speed: ArrayLike,
        *,
        reference_height: ArrayLike | None = None,
        x_start: ArrayLike | None = None,
        periodic: bool = False,
        outside: str = "clamp",
    ):
        self.data = _f(data)
        self.dt = _f(dt)
        self.y0 = _f(y0)
        self.dy = _f(dy)
        self.z0 = _f(z0)
        self.dz = _f(dz)
        self.mean_speed = _f(mean_speed)
        self.periodic = bool(periodic)
        self.outside = outside
        nz = self.data.shape[-1] if self.data.ndim == 4 else 2
        ny = self.data.shape[-2] if self.data.ndim == 4 else 2
        if reference_height is None:
            reference_height = self.z0 + 0.5 * (nz - 1) * self.dz
        self.reference_height = _f(reference_height)
        if x_start is None:
            x_start = 0.0 if self.periodic else 0.5 * (ny - 1) * self.dy
        self.x_start = _f(x_start)

    def __check_init__(self):
        owner = "TurbulentField"
        check.one_of(f"{owner}.outside", self.outside, _OUTSIDE)
        if self.data.ndim != 4 or self.data.shape[0] not in (1, 3):
            raise check.InputError(
                f"{owner}.data: must have shape (c, nt, ny, nz) with c = 1 or 3, got shape "
                f"{self.data.shape}"
            )
        _, nt, ny, nz = self.data.shape
        for name, n in (("nt", nt), ("ny", ny), ("nz", nz)):
            if n < 2:
                raise check.InputError(f"{owner}.data: {name} must be >= 2, got {n} (shape {self.data.shape})")
        for name in ("dt", "y0", "dy", "z0", "dz", "mean_speed", "reference_height", "x_start"):
            _scalar(owner, name, getattr(self, name))
        check.finite(owner, "data", self.data)
        check.positive(owner, "dt", self.dt)
        check.positive(owner, "dy", self.dy)
        check.positive(owner, "dz", self.dz)
        check.positive(owner, "mean_speed", self.mean_speed)
        check.finite(owner, "y0", self.y0)
        check.finite(owner, "z0", self.z0)
        check.finite(owner, "reference_height", self.reference_height)
        check.finite(owner, "x_start", self.x_start)

    # -- grid description -----------------------------------------------------------
    @property
    def n_components(self) -> int:
        """Velocity components held: 1 (``u``) or 3 (``u, v, w``)."""
        return self.data.shape[-4]

    @property
    def n_steps(self) -> int:
        """Number of time slices ``nt``."""
        return self.data.shape[-3]

    @property
    def ny(self) -> int:
        """Number of lateral grid points."""
        return self.data.shape[-2]

    @property
    def nz(self) -> int:
        """Number of vertical grid points."""
        return self.data.shape[-1]

    @property
    def y(self) -> Float[Array, " ny"]:
        """Lateral grid coordinates, m."""
        return self.y0 + self.dy * jnp.arange(self.ny)

    @property
    def z(self) -> Float[Array, " nz"]:
        """Grid heights, m."""
        return self.z0 + self.dz * jnp.arange(self.nz)

    @property
    def times(self) -> Float[Array, " nt"]:
        """File times of the slices, s."""
        return self.dt * jnp.arange(self.n_steps)

    @property
    def period(self) -> Float[Array, ""]:
        r"""Length of the record, s: $n_t\, dt$ when periodic, $(n_t - 1)\, dt$ otherwise
        (InflowWind's ``TotalTime``)."""
        return self.dt * (self.n_steps if self.periodic else self.n_steps - 1)

    # -- evaluation -----------------------------------------------------------------
    def _interpolate(self, t, y, z, x):
        t, y, z, x = jnp.broadcast_arrays(_f(t), _f(y), _f(z), _f(x))
        U = eqx.error_if(self.mean_speed, ~(self.mean_speed > 0), "TurbulentField.mean_speed: must be > 0")
        st = (t + (self.x_start - x) / U) / self.dt
        sy = (y - self.y0) / self.dy
        sz = (z - self.z0) / self.dz
        nt, ny, nz = self.n_steps, self.ny, self.nz
        it0, it1, wt = _locate(st, nt, self.periodic)
        iy0, iy1, wy = _locate(sy, ny, False)
        iz0, iz1, wz = _locate(sz, nz, False)
        d = self.data

        def plane(it):
            c00 = d[:, it, iy0, iz0]
            c01 = d[:, it, iy0, iz1]
            c10 = d[:, it, iy1, iz0]
            c11 = d[:, it, iy1, iz1]
            return (1 - wy) * ((1 - wz) * c00 + wz * c01) + wy * ((1 - wz) * c10 + wz * c11)

        vel = (1 - wt) * plane(it0) + wt * plane(it1)  # (c, *shape)
        if self.outside == "error":
            tol = _GRID_TOL
            bad_y = (sy < -tol) | (sy > ny - 1 + tol)
            bad_z = (sz < -tol) | (sz > nz - 1 + tol)
            vel = eqx.error_if(
                vel,
                jnp.any(bad_y),
                "TurbulentField: a point lies outside the grid in y (lateral); "
                "use outside='clamp' or a wider grid",
            )
            vel = eqx.error_if(
                vel,
                jnp.any(bad_z),
                "TurbulentField: a point lies outside the grid in z (height); "
                "use outside='clamp' or a taller grid",
            )
            if not self.periodic:
                bad_t = (st < -tol) | (st > nt - 1 + tol)
                vel = eqx.error_if(
                    vel,
                    jnp.any(bad_t),
                    "TurbulentField: time (after advection) lies outside the record "
                    "[0, (nt-1) dt]; use a longer field, periodic=True or outside='clamp'",
                )
        return vel

    def velocity(self, t, y, z, *, x: ArrayLike = 0.0):
        r"""Longitudinal velocity at a time and point.

        Args:
            t: time, s.
            y: lateral position, m.
            z: height above ground, m.
            x: downwind position, m (default 0: the rotor plane); enters through the
                advection $\tau = t + (x_{start} - x)/U$.

        Returns:
            $u$, m/s, the broadcast shape.

        Raises:
            RuntimeError: with ``outside = "error"``, a point outside the grid or record
                (equinox's runtime error).
        """
        return self._interpolate(t, y, z, x)[0]

    def velocity_uvw(self, t, y, z, *, x: ArrayLike = 0.0):
        """Velocity components at a time and point.

        Args:
            t: time, s.
            y: lateral position, m.
            z: height above ground, m.
            x: downwind position, m (default 0: the rotor plane).

        Returns:
            ``(u, v, w)``, m/s, each the broadcast shape; $v = w = 0$ when the field holds
            $u$ only.

        Raises:
            RuntimeError: as :meth:`velocity`.
        """
        vel = self._interpolate(t, y, z, x)
        if self.n_components == 1:
            zero = jnp.zeros_like(vel[0])
            return vel[0], zero, zero
        return vel[0], vel[1], vel[2]

    def mean_hub_speed(self):
        """``mean_speed``, m/s: the field's nominal hub-height mean (TurbSim's ``uhub``),
        not a sample mean of the grid."""
        return self.mean_speed
