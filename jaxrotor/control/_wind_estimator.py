r"""ROSCO's immersion-and-invariance wind-speed estimator (``WE_Mode`` 1), in continuous
time: the rotor-effective wind from the rotor's own signals, for TSR tracking and peak
shaving, in place of the filtered hub wind of ``WE_Mode`` 0 (:mod:`jaxrotor.control._tracking`).

The shaft balances $J \dot\Omega = T_a(\Omega, \beta, v) - N T_g$. The estimate

$$\hat v = v_I + \gamma \hat\Omega, \qquad
\dot v_I = \frac{\gamma}{J}\big(N T_g - T_a(\hat\Omega, \beta, \hat v)\big), \qquad
T_a = \max\Big(0, \tfrac12 \rho \pi R^2 \frac{\hat v^3}{\hat\Omega}\, C_p(\lambda, \beta)\Big),
\quad \lambda = \frac{\hat\Omega R}{\hat v}$$

($\hat\Omega$ the filtered rotor speed, the generator speed filter's output over $N$;
$T_g$ the torque command; $\beta$ the actuated collective pitch; $C_p$ bilinear on the
table, held at its edges, as ROSCO's ``interp2d``) obeys
$\dot{\hat v} = \frac{\gamma}{J}(T_a(v) - T_a(\hat v))$ where the rotor follows the model:
the error decays at the rate $\frac{\gamma}{J}\,\partial T_a/\partial v$. ROSCO's toolbox
leaves the adaptation gain $\gamma$ (``WE_Gamma``, m/rad) at 0 for the user to set; jaxrotor's
tuning (:func:`jaxrotor.system.tune_baseline_controller`) gives the error a chosen rate at
rated wind, $\gamma = \omega_e J / (\partial T_a / \partial v)$.

ROSCO switches the estimator off (``WE_Op`` 0, the filtered hub wind instead) while an
input is outside its bounds (pitch below ``PC_MinPit``, torque below 1e-4 of rated); that
switch is not modelled: here the estimator always runs.

??? cite "References"

    - NREL, ROSCO v2.10, ``rosco/controller/src/ControllerBlocks.f90``
      (``WindSpeedEstimator``) and ``Functions.f90`` (``AeroDynTorque``).
    - R. Ortega, F. Mancilla-David, F. Jaramillo, "A globally convergent wind speed
      estimator for wind turbine systems", Int. J. Adaptive Control and Signal Processing
      27, 413-425, 2013 (the immersion-and-invariance estimator).
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from .. import _validate as check


class WindSpeedEstimator(eqx.Module):
    r"""The immersion-and-invariance estimator's constants and power-coefficient table
    (module docstring; ROSCO's ``WE_*`` fields and its ``PerfFileName`` table). SI.

    Attributes:
        gamma: $\gamma$, the adaptation gain (``WE_Gamma``), m/rad, > 0.
        inertia: $J$, the drivetrain's inertia on the low-speed shaft (``WE_Jtot``),
            kg m^2, > 0.
        radius: $R$ (``WE_BladeRadius``), m, > 0.
        air_density: $\rho$ (``WE_RhoAir``), kg/m^3, > 0.
        gearbox_ratio: $N$ (``WE_GearboxRatio``), >= 1.
        pitch: the table's pitch angles, rad, shape (p,), increasing.
        tsr: its tip-speed ratios, shape (l,), increasing.
        power_coefficient: $C_p$, shape (p, l).
    """

    gamma: Float[Array, ""]
    inertia: Float[Array, ""]
    radius: Float[Array, ""]
    air_density: Float[Array, ""]
    gearbox_ratio: Float[Array, ""]
    pitch: Float[Array, " p"]
    tsr: Float[Array, " l"]
    power_coefficient: Float[Array, "p l"]

    def __init__(self, gamma, inertia, radius, air_density, gearbox_ratio, pitch, tsr, power_coefficient):
        f = lambda v: jnp.asarray(v, float)  # noqa: E731
        self.gamma, self.inertia, self.radius, self.air_density = f(gamma), f(inertia), f(radius), f(air_density)
        self.gearbox_ratio, self.pitch, self.tsr = f(gearbox_ratio), f(pitch), f(tsr)
        self.power_coefficient = f(power_coefficient)

    def __check_init__(self):
        owner = "WindSpeedEstimator"
        for name in ("gamma", "inertia", "radius", "air_density"):
            check.positive(owner, name, getattr(self, name))
        check.in_range(owner, "gearbox_ratio", self.gearbox_ratio, 1.0, np.inf)
        check_power_table(owner, self)


def check_power_table(owner: str, estimator) -> None:
    """Refuse an estimator's $C_p$ table (``pitch``, ``tsr``, ``power_coefficient``) that is
    not finite, not of shape (pitch, tsr) with at least 2 of each, or not on increasing axes.

    Raises:
        InputError: naming ``owner`` and the field.
    """
    e = estimator
    check.finite(owner, "power_coefficient", e.power_coefficient)
    if e.power_coefficient.shape != e.pitch.shape + e.tsr.shape or e.pitch.ndim != 1 \
            or e.tsr.ndim != 1 or min(e.pitch.size, e.tsr.size) < 2:
        raise check.InputError(f"{owner}: power_coefficient of shape (pitch, tsr) with at least 2 of each, got "
                               f"{e.power_coefficient.shape} for pitch {e.pitch.shape} and tsr {e.tsr.shape}")
    check.increasing(owner, "pitch", e.pitch)
    check.increasing(owner, "tsr", e.tsr)


def _bilinear(xs, ys, table, x, y):
    """``table`` (len(xs), len(ys)) at (x, y), linear in each, held at the edges."""
    x = jnp.clip(x, xs[0], xs[-1])
    y = jnp.clip(y, ys[0], ys[-1])
    i = jnp.clip(jnp.searchsorted(xs, x, side="right") - 1, 0, xs.size - 2)
    j = jnp.clip(jnp.searchsorted(ys, y, side="right") - 1, 0, ys.size - 2)
    a = (x - xs[i]) / (xs[i + 1] - xs[i])
    b = (y - ys[j]) / (ys[j + 1] - ys[j])
    return ((1 - a) * (1 - b) * table[i, j] + a * (1 - b) * table[i + 1, j] + (1 - a) * b * table[i, j + 1]
            + a * b * table[i + 1, j + 1])


def power_coefficient_at(estimator, pitch, tsr) -> Float[Array, ""]:
    r"""$C_p(\beta, \lambda)$ of an estimator's table, bilinear, held at its edges (ROSCO's
    ``interp2d``).

    Args:
        estimator: a :class:`WindSpeedEstimator` or
            :class:`jaxrotor.control.KalmanWindEstimator`.
        pitch: $\beta$, rad.
        tsr: $\lambda$.
    """
    return _bilinear(estimator.pitch, estimator.tsr, estimator.power_coefficient, pitch, tsr)


def estimator_torque(estimator: WindSpeedEstimator, rotor_speed, pitch, wind) -> Float[Array, ""]:
    r"""$T_a(\hat\Omega, \beta, \hat v)$, the aerodynamic torque the estimator's table gives
    (ROSCO's ``AeroDynTorque``), N m.

    Args:
        estimator: the :class:`WindSpeedEstimator` (or
            :class:`jaxrotor.control.KalmanWindEstimator`).
        rotor_speed: $\hat\Omega$, rad/s, > 0.
        pitch: $\beta$, rad.
        wind: $\hat v$, m/s.
    """
    v = jnp.maximum(wind, 1e-3)
    omega = jnp.maximum(rotor_speed, 1e-6)
    cp = power_coefficient_at(estimator, pitch, omega * estimator.radius / v)
    area = jnp.pi * estimator.radius**2
    return jnp.maximum(0.5 * estimator.air_density * area * v**3 / omega * cp, 0.0)


def estimated_wind(estimator: WindSpeedEstimator, integral, rotor_speed) -> Float[Array, ""]:
    r"""$\hat v = v_I + \gamma \hat\Omega$, m/s (ROSCO's ``WE_Vw``).

    Args:
        estimator: the :class:`WindSpeedEstimator`.
        integral: $v_I$, m/s.
        rotor_speed: $\hat\Omega$, rad/s.
    """
    return integral + estimator.gamma * rotor_speed


def estimator_rate(estimator: WindSpeedEstimator, integral, rotor_speed, pitch, generator_torque) -> Float[Array, ""]:
    r"""$\dot v_I = \frac{\gamma}{J}(N T_g - T_a(\hat\Omega, \beta, \hat v))$, m/s^2.

    Args:
        estimator: the :class:`WindSpeedEstimator`.
        integral: $v_I$, m/s.
        rotor_speed: $\hat\Omega$, rad/s.
        pitch: $\beta$, rad.
        generator_torque: $T_g$, N m on the high-speed shaft.
    """
    wind = estimated_wind(estimator, integral, rotor_speed)
    aero = estimator_torque(estimator, rotor_speed, pitch, wind)
    return estimator.gamma / estimator.inertia * (generator_torque * estimator.gearbox_ratio - aero)
