r"""Tuning the baseline controller (:mod:`jaxrotor.control._baseline`) from the rotor's own
steady aerodynamics and drivetrain, by ROSCO's method.

0. The rotor's $C_P$ and $C_Q$ over a (TSR, pitch) grid (:func:`jaxrotor.aero.cp_surface`,
   :data:`TUNING_TSR` x :data:`TUNING_PITCH_DEG`, one compiled BEM), as bicubic splines:
   ROSCO tunes from the same surface (its ``Cp_Ct_Cq.txt``), with $Q = \tfrac12 \rho \pi
   R^3 v^2 C_Q(\Omega R / v, \beta)$.
1. Region 2: the optimum $C_{P,max}$, $\lambda_{opt}$ and its pitch $\beta_{opt}$ of the
   surface (the grid's best, polished on the spline): the fine pitch is $\beta_{opt}$
   and $k = \rho\pi R^5 C_{P,max} / (2 \lambda_{opt}^3 N^3)$
   (:func:`jaxrotor.control.region2_gain_from_cp`); rated generator speed and torque are
   the turbine's (ServoDyn ``VS_RtGnSp``, ``VS_RtTq``); region 2 1/2 is ServoDyn's line of
   the given slip.
2. Rated wind $V_r$: the wind at which the aerodynamic torque at rated rotor speed and fine
   pitch equals $N T_{rated}$ (Brent's method).
3. Above rated, for each wind $V > V_r$: the steady pitch $\beta_{op}(V)$ at which the
   aerodynamic torque at rated speed is $N T_{rated}$, and the plant
   $A = (\partial Q_a/\partial\Omega)/J$, $B = (\partial Q_a/\partial\beta)/J$ from the
   spline's derivatives (ROSCO differences its table); $J$ the rotor's inertia about the shaft (blades, hub, generator $N^2
   J_g$). The gains of :func:`jaxrotor.control.pi_gains_for_plant` at $\beta_{op}(V)$ make
   the schedule.

4. TSR tracking (``region2``): the torque PI on the rotor-speed plant at rated wind,
   $J\delta\dot\Omega = A J \delta\Omega - N \delta T$ with $A$ at
   $\lambda = \min(\lambda_{opt}, \Omega_r R / V_r)$ and fine pitch (ROSCO's
   ``vs_gain_schedule`` at its last wind below rated):
   :func:`jaxrotor.control.pi_gains_for_plant` with $B = -N / J$, so
   $K_P = J (2\zeta\omega_n + A) / N^2$, $K_I = J \omega_n^2 / N^2$.
5. Peak shaving (``peak_shaving`` $= f$): the steady thrust
   $T(V) = \tfrac12\rho\pi R^2 V^2 C_T(\lambda_{op}, \beta_{op})$ along the schedule
   ($\lambda_{op} = \min(\lambda_{opt}, \Omega_r R / V)$) is capped at $f \max_V T$:
   where it exceeds the cap, the minimum pitch is the one at which
   $\tfrac12\rho\pi R^2 V^2 C_T(\lambda_{op}, \beta) = f \max T$ (Brent's method on the
   $C_T$ spline; ROSCO's ``peak_shaving`` interpolates its table), else fine pitch.
6. The wind estimator (``wind_estimator``): immersion and invariance with its gain from a
   chosen decay rate at rated wind; or ROSCO's extended Kalman filter with ROSCO's pole
   schedule, $A_{op}(V) = (\partial Q_a / \partial\Omega)/J$ along the whole steady
   schedule from 3 m/s to cut-out ($\lambda_{op}$, fine pitch below rated; rated speed and
   $\beta_{op}$ above: ROSCO's ``WE_FOPoles``), at the sample time
   :data:`jaxrotor.control.DEFAULT_SAMPLE_TIME`.

The steady rotor is rigid, in uniform axial wind (:func:`jaxrotor.aero.rotor_performance`);
the elastic blades change the operating pitch by a fraction of a degree, which the PI's
integral absorbs.

??? cite "References"

    - N. Abbas, D. Zalkind, L. Pao, A. Wright, "A reference open-source controller for
      fixed and floating offshore wind turbines", Wind Energy Science 7, 53-73, 2022,
      doi:10.5194/wes-7-53-2022 (section 2: the tuning).
"""

from __future__ import annotations

import dataclasses

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from .. import _validate as check
from ..aero import cp_surface
from ..control import (
    BaselineController,
    PeakShaving,
    PitchController,
    SetpointSmoothing,
    DEFAULT_SAMPLE_TIME,
    KalmanWindEstimator,
    TorqueTracking,
    WindSpeedEstimator,
    pi_gains_for_plant,
    read_discon,
    region2_gain_from_cp,
)
from ..structure import blade_modes_summary
from ..structure import elements as el
from ..turbine import TorqueController
from ._rotor_system import RotorSystem


@dataclasses.dataclass(frozen=True)
class OperatingSchedule:
    """The steady operating schedule the controller was tuned on (all numpy, SI).

    Attributes:
        rated_wind_speed: $V_r$, m/s.
        wind_speed: the winds above rated, m/s, shape (n,).
        pitch: $\\beta_{op}$ there, rad, shape (n,).
        a: $A$, 1/s, shape (n,).
        b: $B$, rad/s^2 per rad, shape (n,).
        kp: $K_P$, rad/(rad/s), shape (n,).
        ki: $K_I$, rad/rad, shape (n,).
        inertia: $J$, kg m^2.
        cp_max: $C_{P,max}$.
        tsr_opt: $\\lambda_{opt}$.
        fine_pitch: $\\beta_{opt}$, rad.
    """

    rated_wind_speed: float
    wind_speed: np.ndarray
    pitch: np.ndarray
    a: np.ndarray
    b: np.ndarray
    kp: np.ndarray
    ki: np.ndarray
    inertia: float
    cp_max: float
    tsr_opt: float
    fine_pitch: float

    def pitch_at(self, wind_speed: float) -> float:
        """The steady pitch at a wind speed, rad (fine pitch below rated)."""
        if wind_speed <= self.rated_wind_speed:
            return self.fine_pitch
        return float(np.interp(wind_speed, self.wind_speed, self.pitch))


def rotor_inertia(system: RotorSystem) -> float:
    r"""$J$: the rotor's inertia about the shaft, kg m^2: the blades' $\int \mu r^2 dr$
    (Gauss on every element, $r$ from the apex), the hub and the generator's $N^2 J_g$.

    Args:
        system: the system.

    Returns:
        $J$, kg m^2.
    """
    p = system.structure.elements
    m = p.mass_density.shape[-2]
    xi, w = np.asarray(el.GAUSS_XI), np.asarray(el.GAUSS_W)
    mu = np.asarray(p.mass_density)  # (B, m, 2)
    length = np.asarray(p.element_length)[..., None, None]
    x = (np.arange(m)[:, None] + xi[None, :]) * length  # (B, m, K)
    r = np.asarray(p.hub_radius)[..., None, None] + x
    dens = mu[..., :1] * (1 - xi) + mu[..., 1:] * xi
    blades = float(np.sum(dens * r**2 * w * length))
    dt = system.turbine.drivetrain
    return blades + float(system.structure.hub_inertia) + float(dt.gearbox_ratio**2 * dt.generator_inertia)


REGION2_MODES = ("kw2", "tsr-wind", "tsr-power", "tsr-torque")
r"""The torque control below rated (:func:`tune_baseline_controller`'s ``region2``): the
torque law $k\omega^2$, or ROSCO's TSR tracking on the wind, the power or the torque."""

WIND_ESTIMATORS = ("hub", "immersion-invariance", "kalman")
r"""The wind estimate of TSR tracking and peak shaving (:func:`tune_baseline_controller`'s
``wind_estimator``): ROSCO's ``WE_Mode`` 0 (the hub wind filtered), 1 (immersion and
invariance on the rotor's torque balance) or 2 (its extended Kalman filter)."""

#: the Cp surface's grid: tip-speed ratios and pitch angles (deg)
TUNING_TSR = np.arange(2.0, 14.01, 0.2)
TUNING_PITCH_DEG = np.arange(-4.0, 45.01, 0.5)


def performance_splines(system: RotorSystem):
    r"""The rotor's steady performance as bicubic splines (SciPy ``RectBivariateSpline``) of
    $C_P$, $C_Q$ and $C_T$ over (tip-speed ratio, collective pitch in rad), from one compiled
    Cp surface of the rigid rotor (:func:`jaxrotor.aero.cp_surface`) on :data:`TUNING_TSR`
    x :data:`TUNING_PITCH_DEG`: what the controller tuning and the rotor-effective wind
    estimate (:func:`jaxrotor.analysis.rotor_effective_wind`) read the rotor from.

    Args:
        system: the system (its turbine, BEM options and solver).

    Returns:
        ``(cp, cq, ct)``: three splines, each called as ``spline.ev(tsr, pitch_rad)``.

    Raises:
        InputError: the surface is not finite on the grid.
    """
    from scipy.interpolate import RectBivariateSpline

    surf = eqx.filter_jit(cp_surface)(system.turbine, jnp.asarray(TUNING_TSR),
                                      jnp.deg2rad(jnp.asarray(TUNING_PITCH_DEG)), options=system.bem_options,
                                      solver=system.bem_solver)
    cp, cq, ct = np.asarray(surf.cp), np.asarray(surf.cq), np.asarray(surf.ct)
    if not (np.all(np.isfinite(cp)) and np.all(np.isfinite(cq)) and np.all(np.isfinite(ct))):
        raise check.InputError("the rotor's Cp surface is not finite on the tuning grid (TSR 2-14, pitch -4 to 45 deg)")
    pitch = np.deg2rad(TUNING_PITCH_DEG)
    return tuple(RectBivariateSpline(TUNING_TSR, pitch, c) for c in (cp, cq, ct))


def tune_baseline_controller(system: RotorSystem, *, natural_frequency: float = 0.8, damping: float = 0.7,
                             slip: float = 0.1, max_pitch_deg: float = 90.0, max_rate_deg_s: float = 8.0,
                             filter_frequency: float | None = None, actuator_frequency: float = 10.0,
                             cut_out: float = 25.0, n_wind: int = 30, constant_power: bool = False,
                             region2: str = "kw2", torque_natural_frequency: float = 0.2, torque_damping: float = 0.7,
                             peak_shaving: float | None = None, wind_estimator: str = "hub",
                             estimator_frequency: float = 0.5) -> tuple[BaselineController, OperatingSchedule]:
    r"""The baseline controller tuned from the system's rotor and drivetrain (module docstring).

    Defaults: $\zeta$ 0.7 as ROSCO's NREL 5-MW example (``zeta_pc``); $\omega_n$ 0.8 rad/s
    (ROSCO's example has 0.6 for the 5-MW rotor: on this one, 0.6 lets a 10 -> 18 m/s wind
    change over 10 s overspeed by 11 %, 0.8 by 7 %, and 1.0 falls into a limit cycle after
    a sudden step, measured with ``tests/control/test_baseline_controller.py``'s set-up);
    the speed filter's corner at ROSCO's default, a quarter of the first edgewise natural
    frequency at rated speed; the pitch rate limit of the NREL 5-MW baseline (8 deg/s);
    region 2 1/2 with its 10 % slip.

    Args:
        system: the system (its turbine's rated generator speed and torque, drivetrain and
            BEM options; its structure's inertia).
        natural_frequency: $\omega_n$ of the closed pitch loop, rad/s.
        damping: $\zeta$.
        slip: region 2 1/2 slip, fraction.
        max_pitch_deg: $\beta_{max}$, deg.
        max_rate_deg_s: $\dot\beta_{max}$, deg/s.
        filter_frequency: the generator-speed filter's corner, rad/s (default: a quarter of
            the blade's first edgewise natural frequency at rated speed, rad/s).
        actuator_frequency: the pitch actuator's bandwidth, rad/s.
        cut_out: the highest wind of the schedule, m/s.
        n_wind: schedule points between rated and cut-out.
        constant_power: region 3 at constant power $P_r = \eta T_{rated} \omega_{rated}$
            (``BaselineController.rated_power``) instead of constant torque. The generator
            torque $P_r / (\eta \omega)$ then falls with the speed: on the rotor,
            $\partial (N T) / \partial \Omega = -N T_{rated} / \Omega_{rated}$ at the
            operating point, added (negated) to the plant's $A J$, so that the PI keeps
            the chosen $\omega_n$ and $\zeta$ (quasi-static: the speed filter's lag left
            out).
        region2: the torque control below rated (:data:`REGION2_MODES`): ``"kw2"`` the
            torque law $k\omega^2$ with region 2 1/2 (ROSCO's ``VS_ControlMode`` 1, with
            ServoDyn's line for ROSCO's PI transitions), or TSR tracking
            (:class:`jaxrotor.control.TorqueTracking`) on the estimated wind
            (``"tsr-wind"``, ``VS_ControlMode`` 2), the power (``"tsr-power"``, 3) or the
            torque (``"tsr-torque"``, 4). Its PI is tuned as ROSCO's (module docstring,
            step 4), and with it ROSCO's set-point smoothing separates the torque and pitch
            loops (:class:`jaxrotor.control.SetpointSmoothing`, the gains of ROSCO's NREL
            5-MW example).
        torque_natural_frequency: $\omega_n$ of the TSR-tracking torque loop, rad/s
            (ROSCO's ``omega_vs``; 0.2 in its examples).
        torque_damping: its $\zeta$ (``zeta_vs``, 0.7).
        peak_shaving: the peak thrust allowed, as a fraction of the unshaved steady peak
            (ROSCO's ``ps_percent``, 0.8 in its examples), in (0, 1]: a minimum pitch
            over the estimated wind (:class:`jaxrotor.control.PeakShaving`, module
            docstring, step 5); None (the default): no peak shaving.
        wind_estimator: the wind that TSR tracking on the wind and peak shaving use
            (:data:`WIND_ESTIMATORS`): ``"hub"``, the hub wind filtered (ROSCO's
            ``WE_Mode`` 0), or ``"immersion-invariance"`` (``WE_Mode`` 1,
            :class:`jaxrotor.control.WindSpeedEstimator`: the rotor's own torque balance on
            this rotor's $C_p$ table, the adaptation gain from ``estimator_frequency``), or
            ``"kalman"`` (``WE_Mode`` 2, :class:`jaxrotor.control.KalmanWindEstimator`:
            ROSCO's extended Kalman filter on the same table, step 6's poles).
        estimator_frequency: $\omega_e$, the rate at which the immersion-and-invariance
            estimate's error decays at rated wind, rad/s: $\gamma = \omega_e J /
            (\partial T_a/\partial v)$ (ROSCO's toolbox leaves ``WE_Gamma`` to the user;
            0.5 rad/s: a 2 s time constant, against the filtered hub wind's 48 s).

    Returns:
        ``(controller, schedule)``: the :class:`jaxrotor.control.BaselineController` and the
        :class:`OperatingSchedule` it was tuned on.

    Raises:
        InputError: a turbine without a torque controller or drivetrain, a non-positive
            frequency or damping, a rotor that does not reach rated torque below cut-out.
    """
    turbine = system.turbine
    if turbine.controller is None or turbine.drivetrain is None:
        raise check.InputError(f"tune_baseline_controller: the turbine {turbine.name!r} needs a torque controller "
                               "(rated generator speed and torque) and a drivetrain")
    for name, v in (("natural_frequency", natural_frequency), ("damping", damping), ("slip", slip),
                    ("torque_natural_frequency", torque_natural_frequency), ("torque_damping", torque_damping)):
        check.positive("tune_baseline_controller", name, v)
    check.one_of("tune_baseline_controller.region2", region2, REGION2_MODES)
    check.one_of("tune_baseline_controller.wind_estimator", wind_estimator, WIND_ESTIMATORS)
    check.positive("tune_baseline_controller", "estimator_frequency", estimator_frequency)
    if wind_estimator != "hub" and region2 != "tsr-wind" and peak_shaving is None:
        raise check.InputError(f"tune_baseline_controller.wind_estimator = {wind_estimator!r}: only TSR tracking on the "
                               f"wind (region2 'tsr-wind') and peak shaving use the estimated wind; region2 is "
                               f"{region2!r} without peak shaving")
    if peak_shaving is not None and not 0.0 < float(peak_shaving) <= 1.0:
        raise check.InputError(f"tune_baseline_controller.peak_shaving: the allowed fraction of the peak thrust must "
                               f"lie in (0, 1], got {peak_shaving!r}")
    from scipy.optimize import brentq, minimize

    n_gear = float(turbine.drivetrain.gearbox_ratio)
    w_rated = float(turbine.controller.rated_generator_speed)
    t_rated = float(turbine.controller.rated_generator_torque)
    omega_r, need = w_rated / n_gear, n_gear * t_rated
    radius = float(turbine.rotor.tip_radius)
    scale = 0.5 * float(turbine.environment.air_density) * np.pi * radius**3  # Q = scale v^2 C_Q
    cp_spline, cq_spline, ct_spline = performance_splines(system)
    # 1. the optimum: the grid's best, polished on the spline
    grid = cp_spline(TUNING_TSR, np.deg2rad(TUNING_PITCH_DEG))
    i, j = np.unravel_index(int(np.argmax(grid)), grid.shape)
    opt = minimize(lambda x: -float(cp_spline(x[0], x[1])[0, 0]), [TUNING_TSR[i], np.deg2rad(TUNING_PITCH_DEG[j])],
                   method="Nelder-Mead", options={"xatol": 1e-7, "fatol": 1e-10})
    tsr_opt, fine = float(opt.x[0]), float(opt.x[1])
    cp_max = float(cp_spline(tsr_opt, fine)[0, 0])

    def torque(v, pitch):  # N m on the low-speed shaft at rated rotor speed
        return scale * v**2 * float(cq_spline(omega_r * radius / v, pitch)[0, 0])

    # 2. the rated wind
    if not torque(cut_out, fine) >= need:
        raise check.InputError(f"tune_baseline_controller: the rotor does not reach rated torque ({need:.4g} N m) "
                               f"at rated speed and fine pitch below cut-out ({cut_out:g} m/s)")
    v_rated = brentq(lambda v: torque(v, fine) - need, max(3.0, omega_r * radius / TUNING_TSR[-1]), cut_out,
                     xtol=1e-10)
    # 3. the schedule above rated and the plant
    winds = np.linspace(v_rated + 0.25, cut_out, n_wind)
    beta = np.array([brentq(lambda b, v=v: torque(v, b) - need, fine, np.deg2rad(TUNING_PITCH_DEG[-1]), xtol=1e-12)
                     for v in winds])
    tsr = omega_r * radius / winds
    dq_dw = scale * winds**2 * cq_spline(tsr, beta, dx=1, grid=False) * radius / winds
    dq_db = scale * winds**2 * cq_spline(tsr, beta, dy=1, grid=False)
    k = float(region2_gain_from_cp(turbine, cp_max, tsr_opt))
    if filter_frequency is None:  # ROSCO: F_LPFCornerFreq = the first edgewise frequency / 4
        modes = blade_modes_summary(turbine, omega_r * 30.0 / np.pi, n_modes=1)
        filter_frequency = 2.0 * np.pi * modes["edge_hz"][0] / 4.0
    inertia = rotor_inertia(system)
    # constant power: J dOmega/dt = Q_a - N P_r / (eta N Omega), d/dOmega of -N T = + N T_rated / Omega_r
    dgen_dw = need / omega_r if constant_power else 0.0
    a, b = (dq_dw + dgen_dw) / inertia, dq_db / inertia
    kp, ki = (np.asarray(g) for g in pi_gains_for_plant(a, b, n_gear, natural_frequency, damping))
    torque_law = TorqueController(k, w_rated, t_rated, slip=slip,
                                  generator_efficiency=turbine.controller.generator_efficiency)
    pitch = PitchController(w_rated, beta, kp, ki, min_pitch=fine, max_pitch=np.deg2rad(max_pitch_deg),
                            max_rate=np.deg2rad(max_rate_deg_s), filter_frequency=filter_frequency,
                            actuator_frequency=actuator_frequency)
    sched = OperatingSchedule(rated_wind_speed=v_rated, wind_speed=winds, pitch=beta, a=a, b=b, kp=kp, ki=ki,
                              inertia=inertia, cp_max=float(cp_max), tsr_opt=float(tsr_opt), fine_pitch=fine)
    rated_power = float(torque_law.generator_efficiency) * t_rated * w_rated if constant_power else None
    tracking = None
    if region2 != "kw2":  # 4. ROSCO's torque PI on the plant at rated wind, the TSR at most the optimum
        tsr_r = min(tsr_opt, omega_r * radius / v_rated)
        a_vs = scale * v_rated**2 * float(cq_spline(tsr_r, fine, dx=1)[0, 0]) * radius / v_rated / inertia
        kt, it = pi_gains_for_plant(a_vs, -n_gear / inertia, n_gear, torque_natural_frequency, torque_damping)
        if not kt > 0:
            raise check.InputError(
                f"tune_baseline_controller: the TSR-tracking torque loop at {torque_natural_frequency:g} rad/s, "
                f"damping {torque_damping:g}, needs a negative proportional gain on this rotor (A = {a_vs:.4g} 1/s "
                f"at rated wind): choose a faster torque_natural_frequency")
        tracking = TorqueTracking(region2.removeprefix("tsr-"), kp=float(kt), ki=float(it), tsr=tsr_opt, radius=radius,
                                  gearbox_ratio=n_gear)
    if peak_shaving is not None:  # 5. the minimum pitch that caps the steady thrust
        pitch = eqx.tree_at(lambda c: c.peak_shaving, pitch, _peak_shaving_table(
            system, ct_spline, sched, omega_r, float(peak_shaving), cut_out), is_leaf=lambda x: x is None)
    # TSR tracking shares the speed error with the pitch loop near rated: ROSCO's examples
    # separate the two by set-point smoothing (its NREL 5-MW gains)
    smoothing = None if tracking is None else SetpointSmoothing(
        float(torque_law.generator_efficiency) * t_rated * w_rated)
    estimator = None
    table = dict(inertia=inertia, radius=radius, air_density=float(turbine.environment.air_density),
                 gearbox_ratio=n_gear, pitch=np.deg2rad(TUNING_PITCH_DEG), tsr=TUNING_TSR,
                 power_coefficient=np.asarray(grid).T)  # step 1's C_p on the grid
    if wind_estimator == "immersion-invariance":  # 6. gamma from the decay rate at rated wind
        h = 1e-3 * v_rated
        slope = (torque(v_rated + h, fine) - torque(v_rated - h, fine)) / (2.0 * h)  # dT_a/dv, N m/(m/s)
        estimator = WindSpeedEstimator(gamma=estimator_frequency * inertia / slope, **table)
    elif wind_estimator == "kalman":  # 6. ROSCO's poles along the whole schedule
        v, tsr_op, pitch_op = _steady_operating_points(sched, omega_r, radius, cut_out)
        poles = scale * v**2 * cq_spline(tsr_op, pitch_op, dx=1, grid=False) * radius / v / inertia
        estimator = KalmanWindEstimator(**table, pole_wind_speed=v, poles=poles, sample_time=DEFAULT_SAMPLE_TIME,
                                        min_pitch=fine, min_torque=1e-4 * t_rated)
    return BaselineController(torque_law, pitch, rated_power=rated_power, tracking=tracking,
                              setpoint_smoothing=smoothing, wind_estimator=estimator), sched


def _steady_operating_points(sched: OperatingSchedule, omega_r: float, radius: float, cut_out: float):
    r"""The steady schedule at 60 winds from 3 m/s to cut-out (ROSCO's tables' winds):
    ``(v, tsr, pitch)``, m/s, -, rad; $\lambda_{op} = \min(\lambda_{opt}, \Omega_r R / v)$ and
    fine pitch below rated, the scheduled pitch above."""
    v = np.linspace(3.0, cut_out, 60)
    return v, np.minimum(sched.tsr_opt, omega_r * radius / v), np.array([sched.pitch_at(x) for x in v])


def _peak_shaving_table(system: RotorSystem, ct_spline, sched: OperatingSchedule, omega_r: float, fraction: float,
                        cut_out: float) -> PeakShaving:
    """ROSCO's peak shaving (module docstring, step 5) over 60 winds from 3 m/s to cut-out."""
    from scipy.optimize import brentq

    turbine = system.turbine
    radius = float(turbine.rotor.tip_radius)
    v, tsr, beta_op = _steady_operating_points(sched, omega_r, radius, cut_out)
    q = 0.5 * float(turbine.environment.air_density) * np.pi * radius**2 * v**2  # thrust = q C_T
    thrust = q * ct_spline(tsr, beta_op, grid=False)
    t_max = fraction * float(np.max(thrust))
    top = np.deg2rad(TUNING_PITCH_DEG[-1])
    min_pitch = np.full_like(v, sched.fine_pitch)
    for i in np.flatnonzero(thrust > t_max):
        def excess(b, i=i):
            return q[i] * float(ct_spline(tsr[i], b)[0, 0]) - t_max
        if excess(top) < 0:
            min_pitch[i] = brentq(excess, beta_op[i], top, xtol=1e-10)
    return PeakShaving(v, min_pitch)


def discon_controller(path, tuned: BaselineController, source: str = "discon") -> BaselineController:
    """The baseline controller of a ROSCO ``DISCON.IN`` (:func:`jaxrotor.control.read_discon`)
    for a system whose own tuning is ``tuned``: the region 2 1/2 slip is the tuned law's,
    and a rated generator speed or torque that differs from the turbine's by more than 2 %
    is a :class:`jaxrotor.errors.PlausibilityWarning` (a file for another turbine?).

    Args:
        path: the ``DISCON.IN``.
        tuned: the controller :func:`tune_baseline_controller` gives for the system.
        source: how the user named the file (a CLI flag or TOML key), for the messages.

    Returns:
        The :class:`jaxrotor.control.BaselineController` of the file.

    Raises:
        InputError: as :func:`jaxrotor.control.read_discon`.
    """
    import warnings

    from ..errors import PlausibilityWarning

    controller = read_discon(path, slip=float(tuned.torque.slip))
    for what, mine, theirs, unit in (
            ("rated generator speed (VS_RefSpd)", tuned.torque.rated_generator_speed,
             controller.torque.rated_generator_speed, "rad/s"),
            ("rated generator torque (VS_RtTq)", tuned.torque.rated_generator_torque,
             controller.torque.rated_generator_torque, "N m"),
            ("pitch reference speed (PC_RefSpd)", tuned.pitch.reference_speed, controller.pitch.reference_speed,
             "rad/s")):
        if abs(float(theirs) / float(mine) - 1.0) > 0.02:
            warnings.warn(f"{source} = {path}: its {what} {float(theirs):.6g} {unit} differs from the turbine's "
                          f"{float(mine):.6g} {unit} by more than 2 % (a DISCON.IN of another turbine?)",
                          PlausibilityWarning, stacklevel=3)
    return controller
