r"""A baseline closed-loop controller with the structure of NREL's ROSCO: variable-speed
generator torque below rated, gain-scheduled PI collective pitch above rated.

Torque: the ServoDyn law of :func:`jaxrotor.control.generator_torque` (region 2
$k\omega^2$, a linear region 2 1/2 of a stated slip, region 3 constant rated torque), with
$k$ from the rotor's own optimum (:func:`jaxrotor.control.region2_gain_from_cp`) when tuned
by :func:`jaxrotor.system.tune_baseline_controller`. With a ``switch_pitch`` (ROSCO's
``PC_Switch``, set by :func:`jaxrotor.control.read_discon`) also ROSCO's region 3
(``VS_ControlMode`` 1, ``VS_ConstPower`` 0: constant torque once the pitch is more than
``PC_Switch`` above fine pitch): rated torque while the pitch is up, whatever the speed
(:func:`torque_command`; blended over the switch $\pm 50\,\%$ by a smoothstep, where ROSCO
switches at once, so that the right-hand side stays continuous). The tuned controller
leaves it out: after a sudden 10 -> 18 m/s step (peak 128 % of rated speed, the integral
wound up to 80 deg) the held torque stalled the rotor into a limit cycle between 6 and
24 rpm, where the ServoDyn law lets the rotor recover. Region 3 at constant power
(``BaselineController.rated_power``, ROSCO's ``VS_ConstPower`` 1) instead of constant torque:
$T = P_r / (\eta\hat\omega)$ on the filtered generator speed, as ROSCO
(:func:`torque_command`); its tuning adds the torque's speed sensitivity to the plant
(:func:`jaxrotor.system.tune_baseline_controller`).

With ROSCO's torque rate limit (``BaselineController.max_torque_rate``, ``VS_MaxRat``
$R$) the applied torque $T_g$ is a state that follows the command $T_c$ (the law above,
:func:`torque_command`) exactly while the command moves slower than $R$:

$$\dot T_g = \mathrm{clip}(\dot T_c + \omega_T (T_c - T_g), -R, R),$$

$\dot T_c$ the command's own rate along the trajectory (the generator acceleration and the
controller's state rates pushed through $T_c$ by forward-mode differentiation), so that
$T_g = T_c$ stays true where the limit does not bind. ROSCO's discrete limiter
(``Functions.f90``, ``ratelimit``: $T_g \leftarrow T_g + \mathrm{clip}((T_c - T_g)/\Delta t,
-R, R)\,\Delta t$) catches up at the full rate until it meets the command; here the
catch-up is at $R$ down to $R/\omega_T$ from the command and exponential within
($\omega_T$ = :data:`TORQUE_CATCH_UP_FREQUENCY`, 10 rad/s, the pitch actuator's default
bandwidth: against ROSCO's compiled controller 0.4 % of rated torque apart in a catch-up,
0.2 % at 20 rad/s; at 50 rad/s the explicit solvers' 0.07-0.09 s steps of a steady run sat
on their stability limit, $h \omega_T \approx 3.5$, and the torque rang at 1.5 % about its
command).

Pitch, in continuous time (the states of :class:`ControllerState`):

$$\dot{\hat\omega} = \omega_f (\omega - \hat\omega) \quad \text{(first-order low-pass of the
generator speed, ROSCO's } F\_LPFType = 1\text{)},$$

$$e = \hat\omega - \omega_{ref}, \qquad \dot I = K_I(\beta)\, e \quad \text{(held while the
command is saturated and } e \text{ drives it further: conditional-integration anti-windup)},$$

$$\beta_c = \mathrm{clip}(K_P(\beta)\, e + \mathrm{clip}(I, \beta_{min}, \beta_{max}),
\beta_{min}, \beta_{max}), \qquad \dot\beta = \mathrm{clip}(\omega_a (\beta_c - \beta),
-\dot\beta_{max}, \dot\beta_{max}),$$

the last a first-order pitch actuator of bandwidth $\omega_a$ with ROSCO's rate limit
(``PC_MaxRat``). The gains are scheduled (linear interpolation, held beyond the ends) on
$\bar\beta$, the actuated pitch through ROSCO's second-order low-pass
(``BlPitchCMeasF``: corner $\omega_s = \omega_f / 4$, damping $\zeta_s = 0.7$,
``Filters.f90``),

$$\ddot{\bar\beta} = \omega_s^2 (\beta - \bar\beta) - 2 \zeta_s \omega_s \dot{\bar\beta}:$$

in a fast pitch transient the gains lag the pitch, as ROSCO's do.
Positive error (overspeed) feathers (positive pitch); the gains are positive. ROSCO's
signs differ (its ``PC_GS_KP`` are negative, its error the other way round); the loop is
the same.

Tuning (ROSCO's method, Abbas et al. 2022, Eqs. 7, 26, 31): the rotor-speed dynamics
linearised about the steady operating point of each wind speed above rated,
$J \delta\dot\Omega = A J\, \delta\Omega + B J\, \delta\beta$ with
$A = (\partial Q_a / \partial \Omega) / J$, $B = (\partial Q_a / \partial \beta) / J$, closed
with the PI on the generator speed $N \Omega$ give
$s^2 - (A + B N K_P) s - B N K_I = 0$; matching $s^2 + 2\zeta\omega_n s + \omega_n^2$,

$$K_P = -\frac{2 \zeta \omega_n + A}{B N}, \qquad K_I = -\frac{\omega_n^2}{B N}$$

(:func:`pi_gains_for_plant`; $A, B < 0$ above rated).

??? cite "References"

    - N. Abbas, D. Zalkind, L. Pao, A. Wright, "A reference open-source controller for
      fixed and floating offshore wind turbines", Wind Energy Science 7, 53-73, 2022,
      doi:10.5194/wes-7-53-2022.
    - J. Jonkman, S. Butterfield, W. Musial, G. Scott, "Definition of a 5-MW Reference
      Wind Turbine for Offshore System Development", NREL/TP-500-38060, 2009, ch. 7
      (the baseline torque and gain-scheduled PI pitch controller).
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from .. import _validate as check
from ..turbine import TorqueController
from ._torque import generator_torque
from ._tracking import (DEFAULT_WIND_FILTER_FREQUENCY, PeakShaving, SetpointSmoothing, TorqueTracking,
                        TorqueTransitions, peak_shaving_pitch, raw_reference_speed, raw_setpoint_shift, saturated_pi,
                        saturated_pi_integral_rate, tracked_speed, transition_integral_rates, transition_limits,
                        transition_torque, wind_estimate_rates)
from ._kalman import KalmanState, KalmanWindEstimator, kalman_initial_state, kalman_rates, kalman_wind
from ._wind_estimator import WindSpeedEstimator, estimated_wind, estimator_rate

#: $\omega_T$, rad/s: how fast a rate-limited generator torque closes on its command once
#: the limit lets go (module docstring)
TORQUE_CATCH_UP_FREQUENCY = 10.0


class PitchController(eqx.Module):
    r"""Gain-scheduled PI collective pitch control on the filtered generator speed
    (module docstring). All angles in rad, speeds on the high-speed shaft.

    Attributes:
        reference_speed: $\omega_{ref}$, generator speed set point, rad/s (rated).
        schedule_pitch: pitch breakpoints of the gain schedule, rad, shape (n,),
            increasing.
        kp: $K_P$ at the breakpoints, rad/(rad/s), shape (n,), >= 0.
        ki: $K_I$ at the breakpoints, rad/rad, shape (n,), >= 0.
        min_pitch: $\beta_{min}$ (fine pitch), rad.
        max_pitch: $\beta_{max}$, rad.
        max_rate: $\dot\beta_{max}$, rad/s, > 0.
        filter_frequency: $\omega_f$, corner of the speed filter, rad/s, > 0.
        actuator_frequency: $\omega_a$, bandwidth of the pitch actuator, rad/s, > 0.
        schedule_frequency: $\omega_s$, corner of the gain schedule's pitch filter, rad/s,
            > 0 (default ROSCO's $\omega_f / 4$).
        schedule_damping: $\zeta_s$ of that filter, > 0 (default ROSCO's 0.7).
        switch_pitch: how far above ``min_pitch`` the pitch must be for region 3's rated
            torque (ROSCO's ``PC_Switch``, 1 deg in its examples), rad, > 0; None (the
            default): no such hold, the torque law alone (module docstring).
        peak_shaving: a :class:`jaxrotor.control.PeakShaving` table that raises the lower
            limit to $\max(\beta_{min}, \beta_{ps}(\hat V_f))$ on the estimated wind
            (ROSCO's ``PS_Mode`` 1); None (the default): ``min_pitch``.
    """

    reference_speed: Float[Array, ""]
    schedule_pitch: Float[Array, " n"]
    kp: Float[Array, " n"]
    ki: Float[Array, " n"]
    min_pitch: Float[Array, ""]
    max_pitch: Float[Array, ""]
    max_rate: Float[Array, ""]
    filter_frequency: Float[Array, ""]
    actuator_frequency: Float[Array, ""]
    schedule_frequency: Float[Array, ""]
    schedule_damping: Float[Array, ""]
    switch_pitch: Float[Array, ""] | None
    peak_shaving: PeakShaving | None

    def __init__(self, reference_speed, schedule_pitch, kp, ki, min_pitch, max_pitch=np.pi / 2,
                 max_rate=8.0 * np.pi / 180.0, filter_frequency=np.pi / 2, actuator_frequency=10.0,
                 schedule_frequency=None, schedule_damping=0.7, switch_pitch=None, peak_shaving=None):
        f = lambda v: jnp.asarray(v, float)  # noqa: E731
        self.reference_speed, self.schedule_pitch, self.kp, self.ki = f(reference_speed), f(schedule_pitch), f(kp), f(
            ki)
        self.min_pitch, self.max_pitch, self.max_rate = f(min_pitch), f(max_pitch), f(max_rate)
        self.filter_frequency, self.actuator_frequency = f(filter_frequency), f(actuator_frequency)
        self.schedule_frequency = 0.25 * self.filter_frequency if schedule_frequency is None else f(
            schedule_frequency)
        self.schedule_damping = f(schedule_damping)
        self.switch_pitch = None if switch_pitch is None else f(switch_pitch)
        self.peak_shaving = peak_shaving

    def __check_init__(self):
        for name in ("reference_speed", "max_rate", "filter_frequency", "actuator_frequency", "schedule_frequency",
                     "schedule_damping") + (() if self.switch_pitch is None else ("switch_pitch",)):
            check.positive("PitchController", name, getattr(self, name))
        for name in ("kp", "ki"):
            check.nonnegative("PitchController", name, getattr(self, name))
        if self.schedule_pitch.ndim != 1 or self.kp.shape != self.schedule_pitch.shape or \
                self.ki.shape != self.schedule_pitch.shape:
            raise check.InputError(f"PitchController: schedule_pitch, kp and ki of one shape (n,), got "
                                   f"{self.schedule_pitch.shape}, {self.kp.shape}, {self.ki.shape}")
        if check.is_concrete(self.schedule_pitch) and np.any(np.diff(np.asarray(self.schedule_pitch)) <= 0):
            raise check.InputError(f"PitchController.schedule_pitch: must increase, got "
                                   f"{np.degrees(np.asarray(self.schedule_pitch)).round(3)} deg")
        if check.is_concrete((self.min_pitch, self.max_pitch)) and not float(self.min_pitch) < float(self.max_pitch):
            raise check.InputError(f"PitchController: min_pitch {np.degrees(float(self.min_pitch)):g} deg must be "
                                   f"below max_pitch {np.degrees(float(self.max_pitch)):g} deg")


class BaselineController(eqx.Module):
    r"""The torque law and the pitch controller together (module docstring).

    Attributes:
        torque: the generator torque law (:class:`jaxrotor.turbine.TorqueController`).
        pitch: the :class:`PitchController`.
        rated_power: region 3 at constant power (ROSCO's ``VS_ConstPower`` 1): the rated
            electrical power $P_r$, W, > 0; the generator torque is then capped by
            $P_r / (\eta \hat\omega)$ on the filtered speed (:func:`loop_torque`). None
            (the default): constant torque above rated.
        max_torque: with ``rated_power``, a cap on that torque (ROSCO's ``VS_MaxTq``), N m,
            > 0; None: no cap.
        tracking: TSR-tracking torque control (:class:`jaxrotor.control.TorqueTracking`,
            ROSCO's ``VS_ControlMode`` 2-4) in place of the torque law's $k\omega^2$ and
            region 2 1/2; None (the default): the torque law.
        wind_filter_frequency: $\omega_{we}$ of the wind-speed estimate (ROSCO's
            ``F_WECornerFreq``), rad/s, > 0; used by the wind reference of ``tracking``
            and by the pitch controller's ``peak_shaving``
            (:mod:`jaxrotor.control._tracking`).
        setpoint_smoothing: ROSCO's set-point smoother (``SS_Mode`` 1,
            :class:`jaxrotor.control.SetpointSmoothing`): the pitch loop's reference raised
            and the TSR-tracking torque loop's lowered by a filtered shift; None (the
            default): none.
        wind_estimator: the estimator of the wind that TSR tracking and peak shaving use:
            ROSCO's immersion and invariance (``WE_Mode`` 1,
            :class:`jaxrotor.control.WindSpeedEstimator`) or its extended Kalman filter
            (``WE_Mode`` 2, :class:`jaxrotor.control.KalmanWindEstimator`); None (the
            default): the filtered hub wind (``WE_Mode`` 0).
        max_torque_rate: $R$, ROSCO's torque rate limit (``VS_MaxRat``), N m/s on the
            high-speed shaft, > 0: the applied torque becomes a state that follows the
            command at most this fast (module docstring); None (the default): the torque
            is the command.
        transitions: ROSCO's PI transitions of the $k\omega^2$ law (``VS_ControlMode`` 1,
            :class:`jaxrotor.control.TorqueTransitions`: regions 1 1/2 and 2 1/2 by two PIs
            and ROSCO's state machine) in place of the torque law's region 2 1/2 line; None
            (the default): the line. Not with ``tracking``.
        torque_on_filtered_speed: the torque law on the filtered generator speed
            $\hat\omega$, as ROSCO's (``Controllers.f90``: ``VS_Rgn2K*GenSpeedF**2``; set by
            :func:`jaxrotor.control.read_discon`); False (the default): on the measured
            speed, as ServoDyn's simple variable-speed control.
    """

    torque: TorqueController
    pitch: PitchController
    rated_power: Float[Array, ""] | None = None
    max_torque: Float[Array, ""] | None = None
    tracking: TorqueTracking | None = None
    wind_filter_frequency: float = DEFAULT_WIND_FILTER_FREQUENCY
    setpoint_smoothing: SetpointSmoothing | None = None
    wind_estimator: WindSpeedEstimator | KalmanWindEstimator | None = None
    max_torque_rate: Float[Array, ""] | None = None
    torque_on_filtered_speed: bool = eqx.field(default=False, static=True)
    transitions: TorqueTransitions | None = None

    def __check_init__(self):
        for name in ("rated_power", "max_torque", "max_torque_rate"):
            if getattr(self, name) is not None:
                check.positive("BaselineController", name, getattr(self, name))
        check.positive("BaselineController", "wind_filter_frequency", self.wind_filter_frequency)
        if self.transitions is not None and self.tracking is not None:
            raise check.InputError("BaselineController.transitions: the PI transitions are those of the k w^2 law "
                                   "(ROSCO's VS_ControlMode 1); TSR tracking (tracking) has none")
        if self.max_torque is not None and self.rated_power is None:
            raise check.InputError("BaselineController.max_torque: caps the constant-power torque, so it needs "
                                   "rated_power (constant torque above rated is capped at the rated torque)")
        if self.tracking is not None and self.tracking.reference != "wind" and check.is_concrete(
                self.torque.region2_gain) and not float(self.torque.region2_gain) > 0:
            raise check.InputError(f"BaselineController.tracking: the {self.tracking.reference!r} reference "
                                   f"(k w^2 inverted) needs a region-2 gain k > 0, got "
                                   f"{float(self.torque.region2_gain):g} N m/(rad/s)^2")


def needs_wind_estimate(controller: BaselineController) -> bool:
    """Whether the controller uses the estimated wind (the wind reference of TSR tracking,
    or peak shaving): its :class:`ControllerState` then carries the estimate and
    :func:`controller_rates` needs the hub wind."""
    return (controller.tracking is not None and controller.tracking.reference == "wind") or (
        controller.pitch.peak_shaving is not None)


class ControllerState(eqx.Module):
    r"""The controller's states.

    Attributes:
        filtered_speed: $\hat\omega$, the low-passed generator speed, rad/s.
        integral: $I$, the PI's integral term, rad.
        pitch: $\beta$, the actuated collective pitch, rad.
        schedule_pitch: $\bar\beta$, the pitch the gains are scheduled on (the actuated
            pitch low-passed), rad.
        schedule_pitch_rate: $\dot{\bar\beta}$, rad/s.
        wind_estimate: $\hat V$, the estimated wind, m/s (with the immersion-and-invariance
            ``wind_estimator``: its integral $v_I$, :func:`controller_wind_estimate`; with the
            Kalman filter the filtered hub wind, ROSCO's ``HorWindV_F``, which starts it);
            None unless the controller needs it (:func:`needs_wind_estimate`).
        filtered_wind_estimate: $\hat V_f$, m/s; as ``wind_estimate``.
        torque_integral: the TSR-tracking torque PI's integral, N m; None without
            ``BaselineController.tracking``.
        reference_speed: $\omega^*$, its filtered generator-speed reference (before the
            clip to $[\omega_{min}, \omega_{rated}]$), rad/s; as ``torque_integral``.
        setpoint_shift: $\Delta\omega$, the set-point smoother's shift, rad/s; None
            without ``BaselineController.setpoint_smoothing``.
        generator_torque: $T_g$, the applied (rate-limited) generator torque, N m; None
            without ``BaselineController.max_torque_rate``.
        transition_integrals: $(I_{ar}, I_{br})$, the integrals of the PI transitions'
            two PIs, N m, shape (2,); None without ``BaselineController.transitions``.
        kalman: the extended Kalman filter's states (:class:`jaxrotor.control.KalmanState`)
            with a :class:`jaxrotor.control.KalmanWindEstimator`; else None.
    """

    filtered_speed: Float[Array, ""]
    integral: Float[Array, ""]
    pitch: Float[Array, ""]
    schedule_pitch: Float[Array, ""]
    schedule_pitch_rate: Float[Array, ""]
    wind_estimate: Float[Array, ""] | None = None
    filtered_wind_estimate: Float[Array, ""] | None = None
    torque_integral: Float[Array, ""] | None = None
    reference_speed: Float[Array, ""] | None = None
    setpoint_shift: Float[Array, ""] | None = None
    generator_torque: Float[Array, ""] | None = None
    kalman: KalmanState | None = None
    transition_integrals: Float[Array, "2"] | None = None

    @staticmethod
    def settled(generator_speed, pitch, controller: BaselineController | None = None,
                hub_wind=None) -> ControllerState:
        """The state of a settled loop: the filter at the speed, the integral, the actuator
        and the schedule's filter at the pitch (ROSCO initialises its integrator at the
        current pitch); with a ``controller`` that estimates the wind, the estimates at
        ``hub_wind``; with TSR tracking, the torque integral at the torque law's
        $k\\omega^2$ (capped by region 3's torque; ROSCO starts it at the measured torque)
        and the reference filter at its input; with a torque rate limit, the applied
        torque at its command.

        Args:
            generator_speed: rad/s.
            pitch: rad.
            controller: the :class:`BaselineController` (default: the pitch loop's states
                only).
            hub_wind: the hub-height horizontal wind, m/s (needed where the controller
                estimates the wind).

        Returns:
            The :class:`ControllerState`.

        Raises:
            InputError: an estimating controller without ``hub_wind``.
        """
        f = lambda v: jnp.asarray(v, float)  # noqa: E731
        w = f(generator_speed)
        state = ControllerState(w, f(pitch), f(pitch), f(pitch), jnp.zeros(()))
        if controller is None:
            return state
        if needs_wind_estimate(controller):
            if hub_wind is None:
                raise check.InputError("ControllerState.settled: the controller estimates the wind (TSR tracking on "
                                       "the wind, or peak shaving): give the hub wind")
            start = f(hub_wind)  # ROSCO starts WE_Vw at HorWindV, and WE_VwI at HorWindV - gamma RotSpeed
            est = controller.wind_estimator
            first = start - est.gamma * w / est.gearbox_ratio if isinstance(est, WindSpeedEstimator) else start
            state = eqx.tree_at(lambda s: (s.wind_estimate, s.filtered_wind_estimate), state, (first, start),
                                is_leaf=lambda x: x is None)
            if isinstance(est, KalmanWindEstimator):  # its torque filter at the torque law's, set below
                kalman = kalman_initial_state(est, w / est.gearbox_ratio, start, controller.torque.region2_gain * w * w)
                state = eqx.tree_at(lambda s: s.kalman, state, kalman, is_leaf=lambda x: x is None)
        if controller.transitions is not None:  # ROSCO starts them at T_om and T_mo
            law = controller.torque
            (om, _), (_, mo) = transition_limits(controller.transitions, law.region2_gain, law.rated_generator_speed)
            state = eqx.tree_at(lambda s: s.transition_integrals, state, jnp.stack([om, mo]),
                                is_leaf=lambda x: x is None)
        tracking = controller.tracking
        if tracking is not None:
            law = controller.torque
            torque = jnp.clip(law.region2_gain * w * w, tracking.min_torque, torque_ceiling(controller, w))
            ref = raw_reference_speed(tracking, law.region2_gain, controller_wind_estimate(controller, state), torque,
                                      w)
            state = eqx.tree_at(lambda s: (s.torque_integral, s.reference_speed), state, (torque, ref),
                                is_leaf=lambda x: x is None)
        if controller.setpoint_smoothing is not None:
            state = eqx.tree_at(lambda s: s.setpoint_shift, state, jnp.zeros(()), is_leaf=lambda x: x is None)
            shift = _raw_shift(controller, state, w, torque_command(controller, state, w))
            state = eqx.tree_at(lambda s: s.setpoint_shift, state, shift)
        if controller.max_torque_rate is not None:
            state = eqx.tree_at(lambda s: s.generator_torque, state, torque_command(controller, state, w),
                                is_leaf=lambda x: x is None)
        if state.kalman is not None:
            state = eqx.tree_at(lambda s: s.kalman.torque, state, loop_torque(controller, state, w))
        return state


def controller_wind_estimate(controller: BaselineController, state: ControllerState):
    r"""$\hat V$, the wind the controller estimates (ROSCO's ``WE_Vw``), m/s: the filtered
    hub wind (``WE_Mode`` 0), the immersion-and-invariance estimate
    $v_I + \gamma \hat\omega / N$ (``WE_Mode`` 1, :mod:`jaxrotor.control._wind_estimator`), or
    the Kalman filter's $v_m + v_t$ (``WE_Mode`` 2, :mod:`jaxrotor.control._kalman`); None
    where the controller estimates none."""
    est = controller.wind_estimator
    if est is None or state.wind_estimate is None:
        return state.wind_estimate
    if isinstance(est, KalmanWindEstimator):
        return kalman_wind(state.kalman)
    return estimated_wind(est, state.wind_estimate, state.filtered_speed / est.gearbox_ratio)


def pi_gains(controller: PitchController, pitch) -> tuple[Float[Array, ""], Float[Array, ""]]:
    """$K_P(\\beta)$ and $K_I(\\beta)$: the schedule interpolated linearly, held beyond its ends.

    Args:
        controller: the :class:`PitchController`.
        pitch: $\\beta$, rad.

    Returns:
        ``(kp, ki)``: rad/(rad/s), rad/rad.
    """
    xs = controller.schedule_pitch
    return jnp.interp(pitch, xs, controller.kp), jnp.interp(pitch, xs, controller.ki)


def torque_ceiling(controller: BaselineController, filtered_speed) -> Float[Array, ""]:
    r"""Region 3's torque $T_3$: the rated torque, or at constant power ROSCO's
    ``VS_ConstPwr_GenTq`` $= P_r / (\eta \hat\omega)$ capped by ``max_torque``, N m.

    Args:
        controller: the :class:`BaselineController`.
        filtered_speed: $\hat\omega$, rad/s.
    """
    law = controller.torque
    if controller.rated_power is None:
        return law.rated_generator_torque
    # ROSCO Controllers.f90: VS_ConstPwr_GenTq = VS_RtPwr / VS_GenEff / GenSpeedF
    region3 = controller.rated_power / (law.generator_efficiency * filtered_speed)
    return region3 if controller.max_torque is None else jnp.minimum(region3, controller.max_torque)


def loop_torque(controller: BaselineController, state: ControllerState, generator_speed) -> Float[Array, ""]:
    r"""The closed loop's applied generator torque, N m on the high-speed shaft: the command
    (:func:`torque_command`), or with a torque rate limit the state that follows it
    (``ControllerState.generator_torque``, module docstring).

    Raises:
        InputError: a rate-limited controller with a state without the torque
            (:meth:`ControllerState.settled` with the controller makes it).
    """
    if controller.max_torque_rate is None:
        return torque_command(controller, state, generator_speed)
    if state.generator_torque is None:
        raise check.InputError("loop_torque: the controller limits the torque rate (VS_MaxRat): its state needs the "
                               "applied torque (ControllerState.settled with the controller)")
    return state.generator_torque


def torque_command(controller: BaselineController, state: ControllerState, generator_speed) -> Float[Array, ""]:
    r"""The closed loop's generator torque command (module docstring): the ServoDyn law; with a
    ``switch_pitch`` the region-3 torque while the pitch is up (ROSCO's region 3); with a
    ``rated_power`` region 3 at constant power; with ``tracking`` the TSR-tracking PI
    (:mod:`jaxrotor.control._tracking`).

    $T = T_{law}(\omega) + h\,(T_3 - T_{law}(\omega))$ with $h = $ smoothstep of
    $(\beta - \beta_{min} - s/2) / s$ clipped to [0, 1], $s$ the switch
    (``PitchController.switch_pitch``): 0 at fine pitch, 1 from $1.5 s$ above it ($h = 0$
    without a switch). Region 3's torque $T_3$ is :func:`torque_ceiling`; at constant power,
    as ROSCO's saturation of every torque command by it, $T \le T_3$: with the ServoDyn
    law, $\min(T_{law}(\omega), P_r / (\eta\hat\omega))$, the law below rated and constant
    electrical power $P_r$ once the filtered speed is above rated (continuous in both
    speeds). With TSR tracking: $\mathrm{sat}_{[T_{min}, T_3]}(K_P(\hat\omega - \omega^*)
    + I_T)$ (ROSCO's ``VS_State`` 6: no switch, no region 2 1/2). With ``transitions``
    (ROSCO's ``VS_ControlMode`` 1) $T_{law}$ is ROSCO's $k\hat\omega^2$ with its PI
    transitions (:func:`jaxrotor.control.transition_torque`) in place of ServoDyn's law. With
    ``torque_on_filtered_speed`` (ROSCO's), $T_{law}(\hat\omega)$ in place of
    $T_{law}(\omega)$.

    Args:
        controller: the :class:`BaselineController`.
        state: the :class:`ControllerState` (the actuated pitch, the filtered speed, the
            TSR-tracking states).
        generator_speed: $\omega$, rad/s.

    Returns:
        N m on the high-speed shaft.
    """
    law, pc = controller.torque, controller.pitch
    w_f = state.filtered_speed
    region3 = torque_ceiling(controller, w_f)
    if controller.tracking is not None:
        tr = controller.tracking
        return saturated_pi(tr.kp, torque_speed_error(controller, state), state.torque_integral, tr.min_torque,
                            region3)
    if controller.transitions is not None:
        servo = transition_torque(controller.transitions, law.region2_gain, law.rated_generator_speed, w_f,
                                  state.transition_integrals, _transition_reference(controller, state),
                                  held=state.generator_torque)  # (ROSCO's error state holds the torque)
    else:
        servo = generator_torque(law, w_f if controller.torque_on_filtered_speed else generator_speed)
    torque = servo
    if pc.switch_pitch is not None:
        x = jnp.clip((state.pitch - pc.min_pitch - 0.5 * pc.switch_pitch) / pc.switch_pitch, 0.0, 1.0)
        h = x * x * (3.0 - 2.0 * x)
        torque = servo + h * (region3 - servo)
    return torque if controller.rated_power is None else jnp.minimum(torque, region3)


def _transition_reference(controller: BaselineController, state: ControllerState):
    """The region 2 1/2 PI's reference: rated speed, less a positive set-point shift, at
    least the minimum speed (ROSCO's ``VS_RefSpd`` in ``VS_ControlMode`` 1)."""
    ref = controller.torque.rated_generator_speed
    if state.setpoint_shift is None:
        return ref
    return jnp.maximum(ref - jnp.maximum(state.setpoint_shift, 0.0), controller.transitions.min_speed)


def torque_speed_error(controller: BaselineController, state: ControllerState) -> Float[Array, ""]:
    r"""$\hat\omega - \omega^*$, the TSR-tracking torque loop's speed error, rad/s: its
    reference clipped and less a positive set-point shift
    (:func:`jaxrotor.control.tracked_speed`)."""
    tr = controller.tracking
    reference = tracked_speed(tr, state.reference_speed, controller.torque.rated_generator_speed, state.setpoint_shift)
    return state.filtered_speed - reference


def lower_pitch_limit(controller: PitchController, state: ControllerState) -> Float[Array, ""]:
    r"""The pitch loop's lower limit, rad: $\beta_{min}$, or with peak shaving
    $\max(\beta_{min}, \beta_{ps}(\hat V_f))$ (ROSCO's ``PC_MinPit``)."""
    if controller.peak_shaving is None:
        return controller.min_pitch
    return jnp.maximum(controller.min_pitch, peak_shaving_pitch(controller.peak_shaving, state.filtered_wind_estimate))


def pitch_speed_error(controller: PitchController, state: ControllerState) -> Float[Array, ""]:
    r"""$e = \hat\omega - \omega_{ref}$, the pitch loop's speed error, rad/s; with set-point
    smoothing the reference raised by a negative shift, $\omega_{ref} - \min(\Delta\omega,
    0)$ (ROSCO's ``PC_RefSpd_SS``)."""
    reference = controller.reference_speed
    if state.setpoint_shift is not None:
        reference = reference - jnp.minimum(state.setpoint_shift, 0.0)
    return state.filtered_speed - reference


def pitch_command(controller: PitchController, state: ControllerState) -> Float[Array, ""]:
    r"""$\beta_c$, the PI's saturated command, rad (module docstring)."""
    kp, _ = pi_gains(controller, state.schedule_pitch)
    e = pitch_speed_error(controller, state)
    return saturated_pi(kp, e, state.integral, lower_pitch_limit(controller, state), controller.max_pitch)


def _raw_shift(controller: BaselineController, state: ControllerState, generator_speed, torque):
    """The set-point smoother's unfiltered shift at a state (electrical power from the loop's
    ``torque`` at it, :func:`loop_torque`)."""
    power = controller.torque.generator_efficiency * torque * generator_speed
    return raw_setpoint_shift(controller.setpoint_smoothing, state.pitch, lower_pitch_limit(controller.pitch, state),
                              power, controller.pitch.reference_speed)


def controller_rates(controller: BaselineController, state: ControllerState, generator_speed,
                     hub_wind=None, generator_acceleration=None) -> ControllerState:
    r"""The time derivative of the controller's states (module docstring).

    Args:
        controller: the :class:`BaselineController`.
        state: the :class:`ControllerState`.
        generator_speed: $\omega$, the measured generator speed, rad/s.
        hub_wind: the hub-height horizontal wind, m/s (ROSCO's ``HorWindV``), where the
            controller estimates the wind (:func:`needs_wind_estimate`).
        generator_acceleration: $\dot\omega$, rad/s^2, where the controller limits the
            torque rate (the command's own rate, module docstring).

    Returns:
        $d(\text{state})/dt$: rad/s^2, rad/s, rad/s, rad/s, rad/s^2 (and m/s^2, m/s^2,
        N m/s, rad/s^2, N m/s for the estimate, the TSR tracking and the applied torque).

    Raises:
        InputError: an estimating controller without ``hub_wind``, a rate-limited one
            without ``generator_acceleration``, or a state without the estimate, the
            tracking's or the applied torque's states (:meth:`ControllerState.settled`
            with the controller makes them).
    """
    pc, tr = controller.pitch, controller.tracking
    if tr is not None and state.torque_integral is None:
        raise check.InputError("controller_rates: TSR tracking needs its states (ControllerState.settled with the "
                               "controller)")
    # the generator torque, for the estimator, the tracking's power reference and the set-point
    # shift (unused terms are dropped by the compiler)
    torque = loop_torque(controller, state, generator_speed)
    _, ki = pi_gains(pc, state.schedule_pitch)
    e = pitch_speed_error(pc, state)
    command = pitch_command(pc, state)
    rates = ControllerState(
        filtered_speed=pc.filter_frequency * (generator_speed - state.filtered_speed),
        integral=saturated_pi_integral_rate(ki, e, state.integral, lower_pitch_limit(pc, state), pc.max_pitch),
        pitch=jnp.clip(pc.actuator_frequency * (command - state.pitch), -pc.max_rate, pc.max_rate),
        schedule_pitch=state.schedule_pitch_rate,
        schedule_pitch_rate=pc.schedule_frequency**2 * (state.pitch - state.schedule_pitch)
        - 2.0 * pc.schedule_damping * pc.schedule_frequency * state.schedule_pitch_rate,
    )
    if needs_wind_estimate(controller):
        est = controller.wind_estimator
        if (hub_wind is None and est is None) or state.wind_estimate is None:
            raise check.InputError("controller_rates: the controller estimates the wind (TSR tracking on the wind, or "
                                   "peak shaving): give the hub wind, and a state with the estimate "
                                   "(ControllerState.settled with the controller)")
        if isinstance(est, KalmanWindEstimator) and (hub_wind is None or state.kalman is None):
            raise check.InputError("controller_rates: the Kalman wind estimator (WE_Mode 2) needs the hub wind (it "
                                   "restarts from it) and a state with the filter's states (ControllerState.settled "
                                   "with the controller)")
        if isinstance(est, WindSpeedEstimator):
            v_rate = estimator_rate(est, state.wind_estimate, state.filtered_speed / est.gearbox_ratio, state.pitch,
                                    torque)
        else:  # the hub wind low-passed: WE_Mode 0's estimate, the Kalman filter's start
            v_rate, _ = wind_estimate_rates(controller.wind_filter_frequency, hub_wind, state.wind_estimate,
                                            state.filtered_wind_estimate)
        if isinstance(est, KalmanWindEstimator):
            rates = eqx.tree_at(lambda s: s.kalman, rates, kalman_rates(
                est, state.kalman, state.filtered_speed / est.gearbox_ratio, state.pitch, torque, pc.filter_frequency),
                is_leaf=lambda x: x is None)
        # every estimate (the hub wind's too) low-passed once more at F_WECornerFreq
        vf_rate = controller.wind_filter_frequency * (controller_wind_estimate(controller, state)
                                                      - state.filtered_wind_estimate)
        rates = eqx.tree_at(lambda s: (s.wind_estimate, s.filtered_wind_estimate), rates, (v_rate, vf_rate),
                            is_leaf=lambda x: x is None)
    if tr is not None:
        law, w_f = controller.torque, state.filtered_speed
        raw = raw_reference_speed(tr, law.region2_gain, controller_wind_estimate(controller, state), torque,
                                  generator_speed)
        integral_rate = saturated_pi_integral_rate(tr.ki, torque_speed_error(controller, state), state.torque_integral,
                                                   tr.min_torque, torque_ceiling(controller, w_f))
        rates = eqx.tree_at(lambda s: (s.torque_integral, s.reference_speed), rates,
                            (integral_rate, tr.reference_frequency * (raw - state.reference_speed)),
                            is_leaf=lambda x: x is None)
    tt = controller.transitions
    if tt is not None:
        if state.transition_integrals is None:
            raise check.InputError("controller_rates: the PI transitions (VS_ControlMode 1) need their integrals in the "
                                   "state (ControllerState.settled with the controller)")
        law = controller.torque
        rates = eqx.tree_at(lambda s: s.transition_integrals, rates, transition_integral_rates(
            tt, law.region2_gain, law.rated_generator_speed, state.filtered_speed, state.transition_integrals,
            _transition_reference(controller, state)), is_leaf=lambda x: x is None)
    ss = controller.setpoint_smoothing
    if ss is not None:
        if state.setpoint_shift is None:
            raise check.InputError("controller_rates: set-point smoothing needs its shift in the state "
                                   "(ControllerState.settled with the controller)")
        shift_rate = ss.frequency * (_raw_shift(controller, state, generator_speed, torque) - state.setpoint_shift)
        rates = eqx.tree_at(lambda s: s.setpoint_shift, rates, shift_rate, is_leaf=lambda x: x is None)
    if controller.max_torque_rate is not None:
        rates = eqx.tree_at(lambda s: s.generator_torque, rates,
                            _applied_torque_rate(controller, state, rates, generator_speed, generator_acceleration),
                            is_leaf=lambda x: x is None)
    return rates


def _applied_torque_rate(controller: BaselineController, state: ControllerState, rates: ControllerState,
                         generator_speed, generator_acceleration):
    r"""$\dot T_g = \mathrm{clip}(\dot T_c + \omega_T (T_c - T_g), -R, R)$ (module
    docstring), N m/s: $\dot T_c$ by forward-mode differentiation of the command along the
    generator acceleration and the other states' ``rates`` ($T_g$'s tangent zero: where the
    command is $T_g$ itself, ROSCO's held torque of :func:`jaxrotor.control.transition_torque`,
    the rate is zero)."""
    if generator_acceleration is None:  # (a state without the torque: loop_torque has said so)
        raise check.InputError("controller_rates: the controller limits the torque rate (VS_MaxRat): give the "
                               "generator acceleration")
    tangent = eqx.tree_at(lambda s: s.generator_torque, rates, jnp.zeros_like(state.generator_torque),
                          is_leaf=lambda x: x is None)
    w = jnp.asarray(generator_speed, float)
    command, command_rate = jax.jvp(lambda speed, st: torque_command(controller, st, speed), (w, state),
                                    (jnp.broadcast_to(jnp.asarray(generator_acceleration, float), w.shape), tangent))
    rate = command_rate + TORQUE_CATCH_UP_FREQUENCY * (command - state.generator_torque)
    return jnp.clip(rate, -controller.max_torque_rate, controller.max_torque_rate)


def pi_gains_for_plant(a, b, gearbox_ratio, natural_frequency, damping):
    r"""ROSCO's PI gains for the linearised rotor-speed plant (module docstring).

    Args:
        a: $A = (\partial Q_a / \partial \Omega) / J$, 1/s, any shape.
        b: $B = (\partial Q_a / \partial \beta) / J$, rad/s^2 per rad (< 0 above rated).
        gearbox_ratio: $N$.
        natural_frequency: $\omega_n$, rad/s.
        damping: $\zeta$.

    Returns:
        ``(kp, ki)`` for the error in generator speed: rad/(rad/s), rad/rad.
    """
    bn = b * gearbox_ratio
    return -(2.0 * damping * natural_frequency + a) / bn, -(natural_frequency**2) / bn
