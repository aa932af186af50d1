r"""ROSCO's extended-Kalman-filter wind-speed estimator (``WE_Mode`` 2), in continuous time:
the rotor-effective wind from the rotor speed, the pitch and the generator torque, for TSR
tracking and peak shaving (beside the filtered hub wind of ``WE_Mode`` 0 and the
immersion-and-invariance estimate of ``WE_Mode`` 1, :mod:`jaxrotor.control._wind_estimator`).

The filter's model (ROSCO's ``ControllerBlocks.f90``, ``WindSpeedEstimator``; after
Knudsen, Bak and Svenstrup 2015) has three states, the rotor speed $\Omega$, a turbulent
wind $v_t$ and a mean wind $v_m$ (the estimate $\hat v = v_m + v_t$):

$$\dot\Omega = \frac{T_a(\Omega_{in}, \beta_{in}, \hat v) - N T_{in}}{J}, \qquad
\dot v_t = -\frac{\pi v_m}{2L} v_t, \qquad \dot v_m = 0,$$

$L = 6R$ the turbulence length scale; its Jacobian
$F = \begin{pmatrix} A_{op}(\hat v) & c & c \\ 0 & -\pi v_m/(2L) & -\pi v_t/(2L) \\ 0&0&0
\end{pmatrix}$, $c = \frac{3 \rho \pi R^2 C_p \hat v^2}{2 J \Omega}$, $A_{op}$ the rotor
speed's linearised pole scheduled on the wind (``WE_FOPoles``), and process noise
$Q = \mathrm{diag}(10^{-5}, \pi v_m^3 T_i^2 / L, 2^2/600)$ with $T_i = 0.18$. The filter
measures the rotor speed, $H = (1, 0, 0)$, with noise $R_m = 0.02$ (rad/s)^2 per sample.

ROSCO steps it once per controller sample $\Delta t$: a prediction
$x \leftarrow x + \Delta t f(x)$, $P \leftarrow P + \Delta t (FP + PF^T + Q - K R_m K^T)$,
then a measurement update $K = P H^T / (H P H^T + R_m)$, $x \leftarrow x + K(\Omega_{in} -
\Omega)$, $P \leftarrow (I - K H) P$. The gain is small ($K_1 \approx 3 \times 10^{-3}$ once
the covariance has settled), and the updates per unit time are
$$\dot x = f(x) + \frac{K (\Omega_{in} - \Omega)}{\Delta t}, \qquad
\dot P = F P + P F^T + Q - K R_m K^T - \frac{K H P}{\Delta t},$$
ROSCO's filter to first order in $K$ and $\Delta t$: a Kalman-Bucy filter whose measurement
noise is $R_m \Delta t$, so that the sample time $\Delta t$ (ServoDyn's ``DT``, ROSCO's
``avrSWAP(3)``) is a parameter of the estimator (:attr:`KalmanWindEstimator.sample_time`).

The inputs are ROSCO's, saturated as ROSCO saturates them: $\Omega_{in}$ the filtered rotor
speed (the filtered generator speed over $N$) at least a quarter of ``VS_MinOMSpd``$/N$,
$\beta_{in}$ the actuated pitch clipped to [``PC_MinPit``, the table's last pitch], and
$T_{in}$ the generator torque through ROSCO's second-order low-pass (``VS_LastGenTrqF``:
the speed filter's corner, damping 0.7) at least $10^{-4}$ of rated torque. $C_p$ is
bilinear on the table, held at its edges (ROSCO's ``interp2d``); $A_{op}$ linear in the
wind, held beyond the table. ROSCO starts the filter at $\Omega = \Omega_{in}$, $v_t = 0$,
$v_m = \max(V_{hub,f}, 3)$, $P = \mathrm{diag}(0.01, 0.01, 1)$
(:func:`kalman_initial_state`). Not modelled: ROSCO's switch to the filtered hub wind
(``WE_Op`` 0) while an input sits on its saturation, and its restart after a NaN.

??? cite "References"

    - NREL, ROSCO v2.10, ``rosco/controller/src/ControllerBlocks.f90``
      (``WindSpeedEstimator``, ``WE_Mode`` 2) and ``Filters.f90`` (``VS_LastGenTrqF``).
    - T. Knudsen, T. Bak, M. Svenstrup, "Survey of wind farm control - power and fatigue
      optimization", Wind Energy 18, 1333-1351, 2015 (the estimator's model).
    - R. E. Kalman, R. S. Bucy, "New results in linear filtering and prediction theory",
      J. Basic Engineering 83, 95-108, 1961 (the continuous-time filter).
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from .. import _validate as check
from ._wind_estimator import check_power_table, estimator_torque, power_coefficient_at

#: ROSCO's fixed constants of ``WE_Mode`` 2 (``ControllerBlocks.f90``): the turbulence length
#: scale in blade radii, the turbulence intensity, the rotor speed's measurement noise per
#: sample ((rad/s)^2), the process noise of the rotor speed ((rad/s)^2/s) and of the mean
#: wind ((m/s)^2/s), the second-order torque filter's damping, and the start covariance
TURBULENCE_LENGTH_RADII = 6.0
TURBULENCE_INTENSITY = 0.18
MEASUREMENT_NOISE = 0.02
SPEED_PROCESS_NOISE = 1e-5
MEAN_WIND_PROCESS_NOISE = 2.0**2 / 600.0
TORQUE_FILTER_DAMPING = 0.7
INITIAL_COVARIANCE = (0.01, 0.01, 1.0)
#: the lowest mean wind ROSCO starts the filter at, m/s
MIN_START_WIND = 3.0


class KalmanWindEstimator(eqx.Module):
    r"""ROSCO's extended-Kalman-filter estimator's constants and tables (module docstring;
    ``DISCON.IN``'s ``WE_*`` fields and its ``PerfFileName`` table). SI.

    Attributes:
        inertia: $J$, the drivetrain's inertia on the low-speed shaft (``WE_Jtot``),
            kg m^2, > 0.
        radius: $R$ (``WE_BladeRadius``), m, > 0.
        air_density: $\rho$ (``WE_RhoAir``), kg/m^3, > 0.
        gearbox_ratio: $N$ (``WE_GearboxRatio``), >= 1.
        pitch: the table's pitch angles, rad, shape (p,), increasing.
        tsr: its tip-speed ratios, shape (l,), increasing.
        power_coefficient: $C_p$, shape (p, l).
        pole_wind_speed: the winds of the pole schedule (``WE_FOPoles_v``), m/s, shape
            (n,), increasing.
        poles: $A_{op}$ there (``WE_FOPoles``), 1/s, shape (n,).
        sample_time: $\Delta t$, the controller's sampling period (ServoDyn's ``DT``), s,
            > 0: the per-sample measurement noise's time scale.
        min_rotor_speed: the rotor speed input's floor (a quarter of ``VS_MinOMSpd``$/N$),
            rad/s, >= 0.
        min_pitch: the pitch input's floor (``PC_MinPit``), rad.
        min_torque: the torque input's floor ($10^{-4}$ ``VS_RtTq``), N m on the
            high-speed shaft, >= 0.
    """

    inertia: Float[Array, ""]
    radius: Float[Array, ""]
    air_density: Float[Array, ""]
    gearbox_ratio: Float[Array, ""]
    pitch: Float[Array, " p"]
    tsr: Float[Array, " l"]
    power_coefficient: Float[Array, "p l"]
    pole_wind_speed: Float[Array, " n"]
    poles: Float[Array, " n"]
    sample_time: Float[Array, ""]
    min_rotor_speed: Float[Array, ""]
    min_pitch: Float[Array, ""]
    min_torque: Float[Array, ""]

    def __init__(self, inertia, radius, air_density, gearbox_ratio, pitch, tsr, power_coefficient, pole_wind_speed,
                 poles, sample_time, min_rotor_speed=0.0, min_pitch=-np.inf, min_torque=0.0):
        f = lambda v: jnp.asarray(v, float)  # noqa: E731
        self.inertia, self.radius, self.air_density, self.gearbox_ratio = (f(inertia), f(radius), f(air_density),
                                                                           f(gearbox_ratio))
        self.pitch, self.tsr, self.power_coefficient = f(pitch), f(tsr), f(power_coefficient)
        self.pole_wind_speed, self.poles, self.sample_time = f(pole_wind_speed), f(poles), f(sample_time)
        self.min_rotor_speed, self.min_pitch, self.min_torque = f(min_rotor_speed), f(min_pitch), f(min_torque)

    def __check_init__(self):
        owner = "KalmanWindEstimator"
        for name in ("inertia", "radius", "air_density", "sample_time"):
            check.positive(owner, name, getattr(self, name))
        for name in ("min_rotor_speed", "min_torque"):
            check.nonnegative(owner, name, getattr(self, name))
        check.in_range(owner, "gearbox_ratio", self.gearbox_ratio, 1.0, np.inf)
        check_power_table(owner, self)
        check.finite(owner, "poles", self.poles)
        if self.poles.ndim != 1 or self.poles.shape != self.pole_wind_speed.shape or self.poles.size < 1:
            raise check.InputError(f"{owner}: poles and pole_wind_speed of one length (n,) >= 1, got "
                                   f"{self.poles.shape} and {self.pole_wind_speed.shape}")
        if self.poles.size > 1:
            check.increasing(owner, "pole_wind_speed", self.pole_wind_speed)


class KalmanState(eqx.Module):
    r"""The extended Kalman filter's states (module docstring).

    Attributes:
        rotor_speed: $\Omega$, the filter's rotor speed, rad/s.
        turbulent_wind: $v_t$, m/s.
        mean_wind: $v_m$, m/s.
        covariance: $P$, shape (3, 3), in the states' units.
        torque: $T_{in}$ before its floor, the generator torque low-passed
            (ROSCO's ``VS_LastGenTrqF``), N m on the high-speed shaft.
        torque_rate: its rate, N m/s.
    """

    rotor_speed: Float[Array, ""]
    turbulent_wind: Float[Array, ""]
    mean_wind: Float[Array, ""]
    covariance: Float[Array, "3 3"]
    torque: Float[Array, ""]
    torque_rate: Float[Array, ""]


def kalman_initial_state(estimator: KalmanWindEstimator, rotor_speed, hub_wind, torque) -> KalmanState:
    r"""ROSCO's start of the filter (``RestartWSE`` 0): $\Omega = \Omega_{in}$, $v_t = 0$,
    $v_m = \max(V_{hub}, 3)$, $P$ = :data:`INITIAL_COVARIANCE` on the diagonal, the torque
    filter at its input.

    Args:
        estimator: the :class:`KalmanWindEstimator`.
        rotor_speed: the filtered rotor speed, rad/s.
        hub_wind: the (filtered) hub-height wind, m/s.
        torque: the generator torque, N m on the high-speed shaft.
    """
    f = lambda v: jnp.asarray(v, float)  # noqa: E731
    return KalmanState(jnp.maximum(f(rotor_speed), estimator.min_rotor_speed), jnp.zeros(()),
                       jnp.maximum(f(hub_wind), MIN_START_WIND), jnp.diag(jnp.asarray(INITIAL_COVARIANCE)),
                       f(torque), jnp.zeros(()))


def kalman_wind(state: KalmanState) -> Float[Array, ""]:
    r"""$\hat v = v_m + v_t$, the estimate (ROSCO's ``WE_Vw``), m/s."""
    return state.mean_wind + state.turbulent_wind


def kalman_rates(estimator: KalmanWindEstimator, state: KalmanState, rotor_speed, pitch, torque,
                 filter_frequency) -> KalmanState:
    r"""The filter's continuous-time rates (module docstring).

    Args:
        estimator: the :class:`KalmanWindEstimator`.
        state: the :class:`KalmanState`.
        rotor_speed: the filtered rotor speed (the filtered generator speed over $N$), rad/s.
        pitch: the actuated collective pitch, rad.
        torque: the applied generator torque, N m on the high-speed shaft.
        filter_frequency: the torque filter's corner (the generator-speed filter's,
            ROSCO's ``F_LPFCornerFreq``), rad/s.

    Returns:
        $d(\text{state})/dt$: rad/s^2, m/s^2, m/s^2, the covariance's rate, N m/s, N m/s^2.
    """
    est = estimator
    omega_in = jnp.maximum(rotor_speed, est.min_rotor_speed)
    pitch_in = jnp.clip(pitch, est.min_pitch, est.pitch[-1])
    torque_in = jnp.maximum(state.torque, est.min_torque)
    v_t, v_m = state.turbulent_wind, state.mean_wind
    wind = jnp.maximum(v_m + v_t, 1e-3)
    omega = jnp.maximum(state.rotor_speed, 1e-6)
    length = TURBULENCE_LENGTH_RADII * est.radius
    pole = jnp.interp(wind, est.pole_wind_speed, est.poles)
    cp = jnp.maximum(power_coefficient_at(est, pitch_in, omega_in * est.radius / wind), 0.0)
    c = 3.0 * est.air_density * jnp.pi * est.radius**2 * cp * wind**2 / (2.0 * est.inertia * omega)
    decay = jnp.pi * v_m / (2.0 * length)
    zero = jnp.zeros(())
    jac = jnp.stack([jnp.stack([pole, c, c]), jnp.stack([zero, -decay, -jnp.pi * v_t / (2.0 * length)]),
                     jnp.zeros(3)])
    q = jnp.diag(jnp.stack([jnp.asarray(SPEED_PROCESS_NOISE), jnp.pi * v_m**3 * TURBULENCE_INTENSITY**2 / length,
                            jnp.asarray(MEAN_WIND_PROCESS_NOISE)]))
    p = state.covariance
    gain = p[:, 0] / (p[0, 0] + MEASUREMENT_NOISE)
    innovation = (omega_in - state.rotor_speed) / est.sample_time
    aero = estimator_torque(est, omega_in, pitch_in, wind)
    model = jnp.stack([(aero - est.gearbox_ratio * torque_in) / est.inertia, -decay * v_t, zero])
    x_rate = model + gain * innovation
    p_rate = (jac @ p + p @ jac.T + q - MEASUREMENT_NOISE * jnp.outer(gain, gain)
              - jnp.outer(gain, p[0, :]) / est.sample_time)
    torque_accel = (filter_frequency**2 * (torque - state.torque)
                    - 2.0 * TORQUE_FILTER_DAMPING * filter_frequency * state.torque_rate)
    return KalmanState(x_rate[0], x_rate[1], x_rate[2], 0.5 * (p_rate + p_rate.T), state.torque_rate, torque_accel)
