r"""Integrated rotor performance from the section loads: thrust, torque, power, Cp, Ct,
and batched Cp surfaces.

Thrust and torque per blade (thesis Eqs. 2.35-2.36, integrated along the span):

$$T_b = \int_{r_h}^{R} p_n\, dr, \qquad Q_b = \int_{r_h}^{R} p_t\, r\, dr,$$

by the trapezoidal rule over :func:`jaxrotor.aero.load_radii`: the sections with zero
load added at the hub and tip radii (CCBlade, default), or the AeroDyn nodes alone
(``BEMOptions(end_nodes="aerodyn")``). Rotor: $T = B T_b$, $Q = B Q_b$, $P = Q \Omega$,

$$C_P = \frac{P}{\frac{\rho}{2} U^3 \pi R^2}, \qquad
C_T = \frac{T}{\frac{\rho}{2} U^2 \pi R^2}, \qquad
C_Q = \frac{Q}{\frac{\rho}{2} U^2 \pi R^3}, \qquad
\lambda = \frac{\Omega R}{U}.$$

??? cite "References"

    - D. Ju, "Modeling of a Wind Turbine Rotor-Blade System and its Applications", PhD
      thesis, University of Calgary, 2017, doi:10.11575/PRISM/26945.
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import optimistix as optx
from jaxtyping import Array, Bool, Float

from ..turbine import OperatingPoint, Turbine
from ._bem import (
    AbstractInductionSolver,
    BEMOptions,
    InflowAngleBracket,
    SectionSolution,
    load_radii,
    loads_at_load_radii,
    section_radius,
    solve_sections,
)


def blade_thrust_torque(
    turbine: Turbine,
    normal_load: Float[Array, "... n"],
    tangential_load: Float[Array, "... n"],
    options: BEMOptions = BEMOptions(),
) -> tuple[Float[Array, "..."], Float[Array, "..."]]:
    """Thrust and torque of one blade from its section loads (module docstring).

    Trapezoidal integration over :func:`load_radii`.

    Args:
        turbine: the turbine (aero blade, rotor radii).
        normal_load: $p_n$ at the radii of :func:`section_radius`, N/m, shape (..., n).
        tangential_load: $p_t$ at the same radii, N/m, shape (..., n).
        options: the BEM options (``end_nodes`` sets the integration radii).

    Returns:
        ``(thrust, torque)``: $T_b$, N, and $Q_b$, N m, shape (...).
    """
    r = load_radii(turbine, options)
    pn = loads_at_load_radii(normal_load, options)
    pt = loads_at_load_radii(tangential_load, options)
    return jnp.trapezoid(pn, r, axis=-1), jnp.trapezoid(pt * r, r, axis=-1)


class RotorPerformance(eqx.Module):
    r"""Steady rotor performance at one operating point (SI units).

    Attributes:
        thrust: rotor thrust, N.
        torque: aerodynamic torque on the low-speed shaft, N m.
        power: aerodynamic power $Q\Omega$, W.
        cp: power coefficient $C_P$; NaN without wind (undefined).
        ct: thrust coefficient $C_T$; NaN without wind.
        cq: torque coefficient $C_Q$; NaN without wind.
        tsr: tip-speed ratio $\lambda$; NaN without wind.
        sections: the per-section BEM solution (one blade; all blades see the same
            uniform inflow).
    """

    thrust: Float[Array, ""]
    torque: Float[Array, ""]
    power: Float[Array, ""]
    cp: Float[Array, ""]
    ct: Float[Array, ""]
    cq: Float[Array, ""]
    tsr: Float[Array, ""]
    sections: SectionSolution

    @property
    def converged(self) -> Bool[Array, ""]:
        """Every section has a physical solution (:class:`~jaxrotor.aero.SectionStatus`)."""
        return jnp.all(self.sections.converged, axis=-1)


def rotor_performance(
    turbine: Turbine,
    op: OperatingPoint,
    *,
    options: BEMOptions = BEMOptions(),
    solver: AbstractInductionSolver = InflowAngleBracket(),
) -> RotorPerformance:
    """Steady BEM performance of the rotor in uniform axial wind.

    No tilt, yaw, precone or shear: the thesis' set-up. The coefficients are those of the
    module docstring.

    Args:
        turbine: the turbine.
        op: wind speed (m/s, >= 0), rotor speed (rad/s, any sign), pitch (rad).
        options: the BEM corrections, see :func:`solve_sections`.
        solver: the induction solver, see :func:`solve_sections`.

    Returns:
        :class:`RotorPerformance`. Without wind (``op.wind_speed == 0``) the loads are
        those of the rotor in still air and the coefficients are NaN (undefined).

    Raises:
        RuntimeError: equinox's runtime error (raised inside ``jit`` too, where the values
            are traced) for a negative or non-finite wind speed or a non-finite rotor
            speed or pitch.
    """
    rotor, env = turbine.rotor, turbine.environment
    wind = eqx.error_if(
        op.wind_speed, ~((op.wind_speed >= 0) & jnp.isfinite(op.rotor_speed) & jnp.isfinite(op.pitch)),
        "OperatingPoint: wind_speed must be finite and >= 0 m/s, rotor_speed and pitch finite",
    )
    radius = section_radius(turbine, options)
    sec = solve_sections(
        turbine, jnp.full_like(radius, wind), op.rotor_speed * radius, op.pitch, options=options, solver=solver
    )
    thrust_b, torque_b = blade_thrust_torque(turbine, sec.normal_load, sec.tangential_load, options)
    thrust = rotor.n_blades * thrust_b
    torque = rotor.n_blades * torque_b
    power = torque * op.rotor_speed
    area = jnp.pi * rotor.tip_radius**2
    # coefficients: undefined (NaN) without wind
    windy = wind > 0
    u = jnp.where(windy, wind, 1.0)
    q = 0.5 * env.air_density * u**2
    undefined = jnp.where(windy, 0.0, jnp.nan)
    return RotorPerformance(
        thrust=thrust,
        torque=torque,
        power=power,
        cp=power / (q * u * area) + undefined,
        ct=thrust / (q * area) + undefined,
        cq=torque / (q * area * rotor.tip_radius) + undefined,
        tsr=op.rotor_speed * rotor.tip_radius / u + undefined,
        sections=sec,
    )


class CpSurface(eqx.Module):
    """Rotor coefficients on a tip-speed-ratio x pitch grid.

    Attributes:
        tsr: tip-speed ratios, shape (n_tsr,).
        pitch: pitch angles, rad, shape (n_pitch,).
        wind_speed: the wind speed of the evaluation, m/s.
        cp: power coefficient, shape (n_tsr, n_pitch).
        ct: thrust coefficient, shape (n_tsr, n_pitch).
        cq: torque coefficient, shape (n_tsr, n_pitch).
        converged: every section solved (:attr:`RotorPerformance.converged`), shape
            (n_tsr, n_pitch).
    """

    tsr: Float[Array, " n_tsr"]
    pitch: Float[Array, " n_pitch"]
    wind_speed: Float[Array, ""]
    cp: Float[Array, "n_tsr n_pitch"]
    ct: Float[Array, "n_tsr n_pitch"]
    cq: Float[Array, "n_tsr n_pitch"]
    converged: Bool[Array, "n_tsr n_pitch"]


def cp_surface(
    turbine: Turbine,
    tsr_grid: Float[Array, " n_tsr"],
    pitch_grid: Float[Array, " n_pitch"],
    *,
    wind_speed: float = 10.0,
    options: BEMOptions = BEMOptions(),
    solver: AbstractInductionSolver = InflowAngleBracket(),
) -> CpSurface:
    """Cp, Ct, Cq over a grid of tip-speed ratios and pitch angles, one ``vmap``.

    The coefficients of a rigid rotor in uniform wind depend on TSR and pitch only
    (no Reynolds-number effects in the polars), so ``wind_speed`` just sets the scale.

    Args:
        turbine: the turbine.
        tsr_grid: tip-speed ratios, shape (n_tsr,).
        pitch_grid: pitch angles, rad, shape (n_pitch,).
        wind_speed: m/s.
        options: the BEM corrections, see :func:`solve_sections`.
        solver: the induction solver, see :func:`solve_sections`.

    Returns:
        The :class:`CpSurface`.
    """
    tsr_grid = jnp.asarray(tsr_grid, float)
    pitch_grid = jnp.asarray(pitch_grid, float)
    tsr_m, pitch_m = jnp.meshgrid(tsr_grid, pitch_grid, indexing="ij")
    wind = jnp.asarray(wind_speed, float)

    def one(tsr, pitch):
        op = OperatingPoint(wind, tsr * wind / turbine.rotor.tip_radius, pitch)
        perf = rotor_performance(turbine, op, options=options, solver=solver)
        return perf.cp, perf.ct, perf.cq, perf.converged

    cp, ct, cq, ok = jax.vmap(one)(tsr_m.ravel(), pitch_m.ravel())
    shape = tsr_m.shape
    return CpSurface(
        tsr=tsr_grid,
        pitch=pitch_grid,
        wind_speed=wind,
        cp=cp.reshape(shape),
        ct=ct.reshape(shape),
        cq=cq.reshape(shape),
        converged=ok.reshape(shape),
    )


class CpOptimum(eqx.Module):
    """Maximum power coefficient and where it occurs.

    Attributes:
        cp: the maximum power coefficient.
        tsr: the tip-speed ratio there.
        pitch: the pitch there, rad.
        ct: the thrust coefficient there.
    """

    cp: Float[Array, ""]
    tsr: Float[Array, ""]
    pitch: Float[Array, ""]
    ct: Float[Array, ""]


@eqx.filter_jit
def _bfgs_optimum(turbine, wind, start, options, solver):
    """BFGS on -Cp over (TSR, pitch) from ``start`` (compiled once per turbine layout)."""

    def perf(x):
        op = OperatingPoint(wind, x[0] * wind / turbine.rotor.tip_radius, x[1])
        return rotor_performance(turbine, op, options=options, solver=solver)

    def loss(x, _):
        return -perf(x).cp

    sol = optx.minimise(loss, optx.BFGS(rtol=1e-9, atol=1e-9), start, max_steps=100, throw=False)
    p = perf(sol.value)
    return sol.value, p.cp, p.ct, p.converged


def optimum_cp(
    turbine: Turbine,
    surface: CpSurface,
    *,
    refine: bool = True,
    options: BEMOptions = BEMOptions(),
    solver: AbstractInductionSolver = InflowAngleBracket(),
) -> CpOptimum:
    """The maximum power coefficient of a rotor.

    The best grid point of ``surface``, then (``refine``) a gradient-based polish of
    (TSR, pitch) with BFGS through the differentiable BEM, kept only if it improves Cp
    and every section converged.

    Args:
        turbine: the turbine the surface was computed for.
        surface: a :class:`CpSurface` (from :func:`cp_surface`).
        refine: polish the best grid point with BFGS.
        options: the BEM corrections, see :func:`solve_sections`.
        solver: the induction solver, see :func:`solve_sections`.

    Returns:
        The :class:`CpOptimum`.
    """
    i, j = np.unravel_index(int(np.argmax(np.asarray(surface.cp))), surface.cp.shape)
    best = CpOptimum(surface.cp[i, j], surface.tsr[i], surface.pitch[j], surface.ct[i, j])
    if not refine:
        return best
    x, cp, ct, converged = _bfgs_optimum(turbine, surface.wind_speed, jnp.stack([best.tsr, best.pitch]), options,
                                         solver)
    if bool(cp > best.cp) and bool(converged):
        return CpOptimum(cp, x[0], x[1], ct)
    return best
