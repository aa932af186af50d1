r"""ROSCO's tip-speed-ratio tracking torque control, peak shaving and its simplest wind-speed
estimate, in continuous time; and the one saturated PI law that the pitch and the torque
loops share.

**Wind-speed estimate** (ROSCO ``WE_Mode`` 0, ``WindSpeedEstimator`` and
``PreFilterMeasuredSignals``): the hub-height horizontal wind $V_{hub}$ through two
first-order low-passes, the second ten times faster than the first,

$$\dot{\hat V} = \frac{\omega_{we}}{10} (V_{hub} - \hat V), \qquad
\dot{\hat V}_f = \omega_{we} (\hat V - \hat V_f)$$

($\omega_{we}$ = ``F_WECornerFreq``, 0.20944 rad/s in ROSCO's examples: a 30 s time
constant for $\hat V$). ROSCO's ``WE_Mode`` 1, the immersion-and-invariance estimate from
the rotor's own torque balance, is :mod:`jaxrotor.control._wind_estimator` (its
$\hat v$ then takes $\hat V$'s place, and $\hat V_f$ low-passes it); ``WE_Mode`` 2, the
extended Kalman filter, is :mod:`jaxrotor.control._kalman` (the same way).

**TSR tracking** (``VS_ControlMode`` 2-4, ``ComputeVariablesSetpoints`` and
``VariableSpeedControl``): a raw generator-speed reference

$$\omega^*_{raw} = \begin{cases}
\lambda_{opt} \hat V N / R & \text{wind (2)} \\
(\max(P_e, 0) / (\eta k))^{1/3} = (\max(T\omega, 0)/k)^{1/3} & \text{power (3)} \\
(\max(T, 0) / k)^{1/2} & \text{torque (4)}
\end{cases}$$

($P_e = \eta T \omega$ the measured electrical power, $T$ the torque command, $k$
``VS_Rgn2K``), low-passed, $\dot\omega^* = \omega_r (\omega^*_{raw} - \omega^*)$
($\omega_r$ = ``F_VSRefSpdCornerFreq``), and clipped to
$[\omega_{min}, \omega_{rated}]$ (``VS_MinOMSpd``, ``VS_RefSpd``); then a PI on the
filtered generator speed $\hat\omega$,

$$T = \mathrm{sat}_{[T_{min}, T_{max}]}\big(K_P (\hat\omega - \omega^*) + I\big),
\qquad \dot I = K_I (\hat\omega - \omega^*)$$

(:func:`saturated_pi`), $T_{max}$ the rated torque, or at constant power
$\min(P_r / (\eta \hat\omega), T_{cap})$. Above rated the reference sits at rated speed
and the integral at $T_{max}$: the torque is region 3's, the pitch loop holds the speed.
ROSCO's gains ``VS_KP``, ``VS_KI`` are negative (its error is $\omega^* - \hat\omega$);
here they are positive and the error the other way round: the same loop. ROSCO's torque
rate limit ``VS_MaxRat`` acts on the command (:mod:`jaxrotor.control._baseline`).

**The** $k\omega^2$ **law with PI transitions** (``VS_ControlMode`` 1, ``VariableSpeedControl``
and ``StateMachine``): two PIs on the filtered speed always run, one that holds rated speed,
$T_{ar} = \mathrm{sat}_{[T_{om}, T_{as}]}(K_P(\hat\omega - \omega_{rated}) + I_{ar})$, one
that holds the minimum speed, $T_{br} = \mathrm{sat}_{[T_{min}, T_{mo}]}(K_P(\hat\omega -
\omega_{min}) + I_{br})$ ($T_{om} = k\omega_{rated}^2$, ``VS_MaxOMTq``; $T_{mo} =
k\omega_{min}^2$, ``VS_MinOMTq``; $T_{as}$ = ``VS_ArSatTq``; one gain pair, ``VS_KP(1)``,
``VS_KI(1)``), and the torque is ROSCO's state machine's:

$$T = \begin{cases} T_{ar} & T_{ar} \ge 1.01\, T_{om} \quad \text{(region 2 1/2)} \\
k\hat\omega^2 & \hat\omega < \omega_{rated},\ T_{br} \ge T_{mo} \quad \text{(region 2)} \\
T_{br} & T_{br} < T_{mo} \quad \text{(region 1 1/2)} \\
T_{held} & \text{otherwise} \end{cases}$$

The last is ROSCO's error state (``VS_State`` 0), which its ``VariableSpeedControl`` gives no
torque of its own: the command keeps its last value. It is met on every ramp through rated,
between the filtered speed passing $\omega_{rated}$ and the region 2 1/2 PI reaching
$1.01\,T_{om}$ (on a 0.01 rated/s ramp 0.3 s, the torque held 20 % of rated below region
3's); $T_{held}$ is the applied torque where the controller has one (a torque rate limit,
``VS_MaxRat``, whose state then stands still), else $k\hat\omega^2$ continued.

(:func:`transition_torque`; region 3, the pitch above ``PC_Switch``, on top of it as for
the other laws). The switches are ROSCO's, steps included: at the first the torque jumps by
at most 1 % of $T_{om}$.

**Peak shaving** (``PS_Mode`` 1, ``PitchSaturation``): the pitch loop's lower limit is
$\max(\beta_{fine}, \beta_{ps}(\hat V_f))$, $\beta_{ps}$ the table ``PS_BldPitchMin``
over ``PS_WindSpeeds`` (linear, held beyond its ends, as ROSCO's ``interp1d``).

**Set-point smoothing** (``SS_Mode`` 1, ``SetpointSmoother``): with TSR tracking, between
the wind at which the reference reaches rated speed and rated wind both loops would
integrate the same speed error, and how the load splits between torque and pitch would be
left to chance. ROSCO shifts the two references apart by a low-passed
$\Delta\omega$, $\dot{\Delta\omega} = \omega_{ss}(\Delta\omega_{raw} - \Delta\omega)$,

$$\Delta\omega_{raw} = \Big(\frac{\beta - \beta_{min}}{0.524}\, g_{vs}
- \frac{P_r - P_e}{P_r}\, g_{pc}\Big)\, \omega_{ref}$$

($\beta$ the actuated pitch, $\beta_{min}$ the pitch loop's lower limit, $0.524$ rad =
30 deg, $g_{vs}, g_{pc}$ = ``SS_VSGain``, ``SS_PCGain``, $\omega_{ss}$ =
``F_SSCornerFreq``, $\omega_{ref}$ = ``PC_RefSpd``): a positive shift lowers the torque
loop's reference (the pitch is up: the torque goes to its limit), a negative one raises the
pitch loop's (the power is below rated: the pitch stays down).

**The saturated PI in continuous time.** ROSCO integrates, clamps the integral to
$[lo, hi]$ and saturates the sum, every 10 ms. Here

$$u = \mathrm{clip}(K_P e + \mathrm{clip}(I, lo, hi), lo, hi), \qquad
\dot I = \begin{cases} 0 & I \ge hi,\ e > 0 \text{ or } I \le lo,\ e < 0 \\
K_I e & \text{otherwise} \end{cases} \; - \; c\,(I - \mathrm{clip}(I, lo, hi)),$$

conditional integration and, where the limits move (peak shaving's minimum pitch, the
constant-power torque), a back-calculation at $c$ = :data:`CLAMP_RATE` that pulls the
integral onto the limit as ROSCO's clamp does at once.

??? cite "References"

    - NREL, ROSCO v2.10, ``rosco/controller/src/ControllerBlocks.f90``,
      ``Controllers.f90``, ``Filters.f90`` (github.com/NREL/ROSCO), and its documentation
      of the ``DISCON.IN`` fields, https://rosco.readthedocs.io.
    - N. Abbas, D. Zalkind, L. Pao, A. Wright, "A reference open-source controller for
      fixed and floating offshore wind turbines", Wind Energy Science 7, 53-73, 2022,
      doi:10.5194/wes-7-53-2022 (section 2.2: TSR tracking; 2.5: peak shaving).
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from .. import _validate as check

CLAMP_RATE = 10.0
"""1/s: the back-calculation rate that pulls a PI's integral onto a moving limit (module
docstring), as fast as the pitch actuator."""

TRACKING_REFERENCES = ("wind", "power", "torque")
"""TSR tracking's speed references, ROSCO's ``VS_ControlMode`` 2, 3 and 4."""

DEFAULT_WIND_FILTER_FREQUENCY = 0.20944
"""rad/s: ROSCO's ``F_WECornerFreq`` of its examples (the hub wind's filter corner is a
tenth of it)."""


class TorqueTransitions(eqx.Module):
    r"""ROSCO's PI transitions of the $k\omega^2$ law (module docstring,
    ``VS_ControlMode`` 1), SI, speeds on the high-speed shaft.

    Attributes:
        kp: $K_P$, N m/(rad/s), >= 0 (ROSCO's ``-VS_KP(1)``).
        ki: $K_I$, N m/rad, >= 0 (``-VS_KI(1)``).
        min_speed: $\omega_{min}$, the region 1 1/2 PI's reference (``VS_MinOMSpd``),
            rad/s, >= 0.
        min_torque: $T_{min}$, its floor (``VS_MinTq``), N m, >= 0.
        saturation_torque: $T_{as}$, the region 2 1/2 PI's ceiling (``VS_ArSatTq``), N m,
            > 0.
    """

    kp: Float[Array, ""]
    ki: Float[Array, ""]
    min_speed: Float[Array, ""]
    min_torque: Float[Array, ""]
    saturation_torque: Float[Array, ""]

    def __init__(self, kp, ki, min_speed, min_torque, saturation_torque):
        f = lambda v: jnp.asarray(v, float)  # noqa: E731
        self.kp, self.ki, self.min_speed = f(kp), f(ki), f(min_speed)
        self.min_torque, self.saturation_torque = f(min_torque), f(saturation_torque)

    def __check_init__(self):
        for name in ("kp", "ki", "min_speed", "min_torque"):
            check.nonnegative("TorqueTransitions", name, getattr(self, name))
        check.positive("TorqueTransitions", "saturation_torque", self.saturation_torque)


#: ROSCO's margin above $T_{om}$ at which region 2 1/2 takes over (``StateMachine``)
TRANSITION_MARGIN = 1.01


def transition_limits(transitions: TorqueTransitions, region2_gain, rated_speed):
    r"""The two PIs' limits: ``((T_om, T_as), (T_min, T_mo))``, N m (module docstring)."""
    t = transitions
    return ((region2_gain * rated_speed**2, t.saturation_torque),
            (t.min_torque, region2_gain * t.min_speed**2))


def transition_torque(transitions: TorqueTransitions, region2_gain, rated_speed, filtered_speed, integrals,
                      reference_speed=None, held=None) -> Float[Array, ""]:
    r"""$T$ of the $k\omega^2$ law with ROSCO's PI transitions (module docstring), N m.

    Args:
        transitions: the :class:`TorqueTransitions`.
        region2_gain: $k$, N m/(rad/s)^2.
        rated_speed: $\omega_{rated}$ (``VS_RefSpd``), rad/s.
        filtered_speed: $\hat\omega$, rad/s.
        integrals: $(I_{ar}, I_{br})$, N m, shape (2,).
        reference_speed: the region 2 1/2 PI's reference, rad/s (default $\omega_{rated}$;
            with set-point smoothing lowered by a positive shift, as ROSCO's
            ``VS_RefSpd``).
        held: $T_{held}$, N m (default $k\hat\omega^2$).
    """
    t, w = transitions, filtered_speed
    ref = rated_speed if reference_speed is None else reference_speed
    (om, sat), (lo, mo) = transition_limits(t, region2_gain, rated_speed)
    above = saturated_pi(t.kp, w - ref, integrals[0], om, sat)
    below = saturated_pi(t.kp, w - t.min_speed, integrals[1], lo, mo)
    law = region2_gain * w * w
    held = law if held is None else held
    return jnp.where(above >= TRANSITION_MARGIN * om, above,
                     jnp.where((w < rated_speed) & (below >= mo), law, jnp.where(below < mo, below, held)))


def transition_integral_rates(transitions: TorqueTransitions, region2_gain, rated_speed, filtered_speed,
                              integrals, reference_speed=None) -> Float[Array, "2"]:
    r"""$(\dot I_{ar}, \dot I_{br})$, N m/s: both PIs always run (module docstring; the
    arguments as :func:`transition_torque`'s)."""
    t, w = transitions, filtered_speed
    ref = rated_speed if reference_speed is None else reference_speed
    (om, sat), (lo, mo) = transition_limits(t, region2_gain, rated_speed)
    return jnp.stack([saturated_pi_integral_rate(t.ki, w - ref, integrals[0], om, sat),
                      saturated_pi_integral_rate(t.ki, w - t.min_speed, integrals[1], lo, mo)])


def saturated_pi(kp, error, integral, lo, hi) -> Float[Array, ""]:
    r"""The saturated PI's output $\mathrm{clip}(K_P e + \mathrm{clip}(I, lo, hi), lo, hi)$
    (module docstring). Any units, consistent."""
    return jnp.clip(kp * error + jnp.clip(integral, lo, hi), lo, hi)


def saturated_pi_integral_rate(ki, error, integral, lo, hi) -> Float[Array, ""]:
    r"""$\dot I$ of the saturated PI: conditional integration and the back-calculation onto
    the limits (module docstring). Any units, consistent."""
    held = ((integral >= hi) & (error > 0)) | ((integral <= lo) & (error < 0))
    return jnp.where(held, 0.0, ki * error) - CLAMP_RATE * (integral - jnp.clip(integral, lo, hi))


class TorqueTracking(eqx.Module):
    r"""TSR-tracking torque control (module docstring), SI, speeds on the high-speed shaft.

    Attributes:
        reference: the speed reference: ``"wind"`` ($\lambda_{opt}\hat V N/R$, ROSCO's
            ``VS_ControlMode`` 2), ``"power"`` (3) or ``"torque"`` (4).
        kp: $K_P$, N m/(rad/s), >= 0 (ROSCO's ``-VS_KP``).
        ki: $K_I$, N m/rad, >= 0 (``-VS_KI``).
        tsr: $\lambda_{opt}$ (``VS_TSRopt``), > 0.
        radius: $R$, the rotor radius, m (``WE_BladeRadius``), > 0.
        gearbox_ratio: $N$ (``WE_GearboxRatio``), > 0.
        min_speed: $\omega_{min}$, rad/s (``VS_MinOMSpd``), >= 0.
        min_torque: $T_{min}$, N m (``VS_MinTq``), >= 0.
        reference_frequency: $\omega_r$, the reference's filter corner, rad/s
            (``F_VSRefSpdCornerFreq``), > 0.
    """

    reference: str = eqx.field(static=True)
    kp: Float[Array, ""]
    ki: Float[Array, ""]
    tsr: Float[Array, ""]
    radius: Float[Array, ""]
    gearbox_ratio: Float[Array, ""]
    min_speed: Float[Array, ""]
    min_torque: Float[Array, ""]
    reference_frequency: Float[Array, ""]

    def __init__(self, reference, kp, ki, tsr, radius, gearbox_ratio, min_speed=0.0, min_torque=0.0,
                 reference_frequency=DEFAULT_WIND_FILTER_FREQUENCY):
        check.one_of("TorqueTracking.reference", reference, TRACKING_REFERENCES)
        self.reference = reference
        f = lambda v: jnp.asarray(v, float)  # noqa: E731
        self.kp, self.ki, self.tsr, self.radius, self.gearbox_ratio = f(kp), f(ki), f(tsr), f(radius), f(gearbox_ratio)
        self.min_speed, self.min_torque, self.reference_frequency = f(min_speed), f(min_torque), f(reference_frequency)

    def __check_init__(self):
        for name in ("tsr", "radius", "gearbox_ratio", "reference_frequency"):
            check.positive("TorqueTracking", name, getattr(self, name))
        for name in ("kp", "ki", "min_speed", "min_torque"):
            check.nonnegative("TorqueTracking", name, getattr(self, name))


class SetpointSmoothing(eqx.Module):
    r"""ROSCO's set-point smoother (module docstring).

    Attributes:
        torque_gain: $g_{vs}$ (``SS_VSGain``), >= 0; 1 in ROSCO's examples.
        pitch_gain: $g_{pc}$ (``SS_PCGain``), >= 0; 0.05 in ROSCO's NREL 5-MW example.
        frequency: $\omega_{ss}$, the shift's filter corner, rad/s (``F_SSCornerFreq``),
            > 0; 0.6283 in ROSCO's examples.
        rated_power: $P_r$, the rated electrical power, W (``VS_RtPwr``), > 0.
    """

    torque_gain: Float[Array, ""]
    pitch_gain: Float[Array, ""]
    frequency: Float[Array, ""]
    rated_power: Float[Array, ""]

    def __init__(self, rated_power, torque_gain=1.0, pitch_gain=0.05, frequency=0.6283):
        f = lambda v: jnp.asarray(v, float)  # noqa: E731
        self.torque_gain, self.pitch_gain, self.frequency, self.rated_power = (
            f(torque_gain), f(pitch_gain), f(frequency), f(rated_power))

    def __check_init__(self):
        for name in ("frequency", "rated_power"):
            check.positive("SetpointSmoothing", name, getattr(self, name))
        for name in ("torque_gain", "pitch_gain"):
            check.nonnegative("SetpointSmoothing", name, getattr(self, name))


def raw_setpoint_shift(smoothing: SetpointSmoothing, pitch, min_pitch, electrical_power, reference_speed):
    r"""$\Delta\omega_{raw}$ of the set-point smoother (module docstring), rad/s.

    Args:
        smoothing: the :class:`SetpointSmoothing`.
        pitch: $\beta$, the actuated pitch, rad.
        min_pitch: $\beta_{min}$, the pitch loop's lower limit, rad.
        electrical_power: $P_e$, W.
        reference_speed: $\omega_{ref}$, the pitch loop's reference, rad/s.
    """
    shortfall = (smoothing.rated_power - electrical_power) / smoothing.rated_power
    return ((pitch - min_pitch) / 0.524 * smoothing.torque_gain - shortfall * smoothing.pitch_gain) * reference_speed


class PeakShaving(eqx.Module):
    r"""Peak shaving's minimum pitch over the estimated wind (module docstring).

    Attributes:
        wind_speed: the table's winds, m/s, shape (n,), increasing (``PS_WindSpeeds``).
        min_pitch: $\beta_{ps}$ there, rad, shape (n,) (``PS_BldPitchMin``).
    """

    wind_speed: Float[Array, " n"]
    min_pitch: Float[Array, " n"]

    def __init__(self, wind_speed, min_pitch):
        self.wind_speed, self.min_pitch = jnp.asarray(wind_speed, float), jnp.asarray(min_pitch, float)

    def __check_init__(self):
        if self.wind_speed.ndim != 1 or self.min_pitch.shape != self.wind_speed.shape or self.wind_speed.size < 1:
            raise check.InputError(f"PeakShaving: wind_speed and min_pitch of one shape (n,), n >= 1, got "
                                   f"{self.wind_speed.shape} and {self.min_pitch.shape}")
        check.finite("PeakShaving", "wind_speed", self.wind_speed)  # a NaN would pass the order test below
        check.finite("PeakShaving", "min_pitch", self.min_pitch)
        if check.is_concrete(self.wind_speed) and np.any(np.diff(np.asarray(self.wind_speed)) <= 0):
            raise check.InputError(f"PeakShaving.wind_speed: must increase, got "
                                   f"{np.asarray(self.wind_speed).round(4)} m/s")


def peak_shaving_pitch(shaving: PeakShaving, wind_estimate) -> Float[Array, ""]:
    r"""$\beta_{ps}(\hat V_f)$, rad: the table interpolated linearly, held beyond its ends.

    Args:
        shaving: the :class:`PeakShaving`.
        wind_estimate: $\hat V_f$, m/s.
    """
    return jnp.interp(wind_estimate, shaving.wind_speed, shaving.min_pitch)


def wind_estimate_rates(filter_frequency, hub_wind, estimate, filtered_estimate):
    r"""$(\dot{\hat V}, \dot{\hat V}_f)$ of the wind-speed estimate (module docstring), m/s^2.

    Args:
        filter_frequency: $\omega_{we}$, rad/s.
        hub_wind: $V_{hub}$, m/s.
        estimate: $\hat V$, m/s.
        filtered_estimate: $\hat V_f$, m/s.
    """
    return (0.1 * filter_frequency * (hub_wind - estimate),
            filter_frequency * (estimate - filtered_estimate))


def raw_reference_speed(tracking: TorqueTracking, region2_gain, wind_estimate, torque, generator_speed):
    r"""$\omega^*_{raw}$, the unfiltered generator-speed reference (module docstring), rad/s.

    Args:
        tracking: the :class:`TorqueTracking`.
        region2_gain: $k$, N m/(rad/s)^2 (used by the power and torque references).
        wind_estimate: $\hat V$, m/s (the wind reference; ignored otherwise, may be None).
        torque: $T$, the torque command, N m.
        generator_speed: $\omega$, rad/s.
    """
    if tracking.reference == "wind":
        return tracking.tsr * wind_estimate / tracking.radius * tracking.gearbox_ratio
    tiny = 1e-30  # keeps the root's derivative finite at zero
    if tracking.reference == "power":
        return jnp.cbrt(jnp.maximum(torque * generator_speed / region2_gain, tiny))
    return jnp.sqrt(jnp.maximum(torque / region2_gain, tiny))


def tracked_speed(tracking: TorqueTracking, reference_speed, rated_speed, setpoint_shift=None) -> Float[Array, ""]:
    r"""The torque loop's reference, rad/s: $\omega^*$ clipped to
    $[\omega_{min}, \omega_{rated}]$, less a positive set-point shift, at least
    $\omega_{min}$ (module docstring; ROSCO's order).

    Args:
        tracking: the :class:`TorqueTracking`.
        reference_speed: the filtered reference, rad/s.
        rated_speed: $\omega_{rated}$ (``VS_RefSpd``), rad/s.
        setpoint_shift: $\Delta\omega$, rad/s (None: no smoothing).
    """
    ref = jnp.maximum(jnp.minimum(reference_speed, rated_speed), tracking.min_speed)
    if setpoint_shift is not None:
        ref = jnp.maximum(ref - jnp.maximum(setpoint_shift, 0.0), tracking.min_speed)
    return ref
