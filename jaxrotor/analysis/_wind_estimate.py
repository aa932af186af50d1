r"""The rotor-effective wind speed of a measured record, from the rotor's torque balance:
what a model needs for a record whose turbulent field nobody knows.

The shaft of the rigid drivetrain (the model's, :func:`jaxrotor.system.rotor_inertia`)
balances

$$ J \dot\Omega = T_a - N T_g, \qquad
T_a = \tfrac12 \rho \pi R^3 v^2 \, C_Q\!\left(\frac{\Omega R}{v}, \beta\right), $$

with $J$ the rotor's inertia about the shaft including the generator's $N^2 J_g$, $N$ the
gearbox ratio, $T_g$ the generator torque (``GenTq``, high-speed shaft), $\beta$ the
collective pitch and $C_Q$ the rigid rotor's steady torque coefficient
(:func:`jaxrotor.system.performance_splines`). Given the measured $\Omega(t)$, $T_g(t)$ and
$\beta(t)$, the aerodynamic torque follows from the first equation and the wind speed $v$
from the second: the speed of a uniform steady wind that gives that torque, the
*rotor-effective* wind (Oestergaard, Brath and Poulsen, "Estimation of effective wind
speed", J. Phys. Conf. Ser. 75, 2007). ROSCO's immersion-and-invariance estimator
(``WE_Mode`` 1, :class:`jaxrotor.control.WindSpeedEstimator`) solves the same balance on
line, causally, with an adaptation gain instead of the derivative; a record read after the
fact needs neither its lag nor its gain.

Off line the derivative need not be causal: $\Omega$, $T_g$ and $\beta$ are averaged over
one revolution about each sample (in azimuth $\psi = \int \Omega\, dt$: the exact zeros
of a comb at 1P, 2P, 3P, ... whatever the speed does), then low-passed forwards and
backwards (a zero-phase Butterworth, ``scipy.signal.filtfilt``) below the rotor frequency
(by default at half the record's mean $\Omega / 2\pi$), and $\dot\Omega$ is the filtered
speed's central difference. Zero at 1P, not only below the blade passing: a blade fault (a
mass or pitch imbalance) drives the shaft at 1P, and an estimate that let it through would
explain the fault as wind. The Butterworth alone (second order, forwards and backwards)
passes $1/17$ of a 1P torque at its default corner: on a 600 s ice record in a 10 % field
the added mass came out 7 % low with it (6 times its bound), 1.4 % with the average. Within half a revolution of
the record's ends the average spans what there is. The
speed $v$ is the first crossing, from low winds, of $T_a$ by $v \mapsto T_a(v)$ on a grid
(where the rotor is not stalled this curve rises and the crossing is unique).

What it leaves out: the blades' elastic deformation and the induction's dynamics (the
steady rigid-rotor $C_Q$), drivetrain losses, and everything the disc does not average:
shear, the turbulence's spatial variation over the disc, the lateral and vertical
components. A model driven by the estimate sees the common-mode inflow, not what each blade
samples on its way round.
"""

from __future__ import annotations

import numpy as np

from .. import _validate as check
from ..system import RotorSystem, performance_splines, rotor_inertia
from ..wind import WindTimeSeries

#: the default low-pass of the estimate, as a fraction of the record's mean rotor frequency
#: (1P): 0.15 Hz at 18 rpm
CUTOFF_PER_ROTOR_FREQUENCY = 0.5

#: the estimate's samples per second, per Hz of the cutoff (the filtered signals decimated)
SAMPLES_PER_CUTOFF = 10

#: the wind speeds searched, m/s (a grid of 0.05 m/s)
WIND_GRID = np.arange(1.0, 40.0 + 1e-9, 0.05)


def _low_pass(x: np.ndarray, fs: float, cutoff: float) -> np.ndarray:
    from scipy.signal import butter, filtfilt

    b, a = butter(2, cutoff, fs=fs)
    return filtfilt(b, a, x, padlen=min(3 * max(len(a), len(b)), len(x) - 1))


def revolution_average(time, rotor_speed, x) -> np.ndarray:
    r"""The mean of ``x`` over the revolution centred on each sample,
    $\bar x(t) = \frac{1}{2\pi} \int_{\psi(t) - \pi}^{\psi(t) + \pi} x \, d\psi$ with
    $\psi = \int \Omega\, dt$ (trapezoidal): a comb with zeros at every multiple of the
    rotor frequency, at any rotor speed history. Near the ends the span is what the record
    holds (its mean there).

    Args:
        time: s, shape (n,), increasing.
        rotor_speed: $\Omega$, rad/s, shape (n,), positive.
        x: shape (n,) or (n, k).

    Returns:
        $\bar x$, the shape of ``x``.
    """
    from scipy.integrate import cumulative_trapezoid

    t, omega, x = np.asarray(time, float), np.asarray(rotor_speed, float), np.asarray(x, float)
    psi = cumulative_trapezoid(omega, t, initial=0.0)
    xs = x.reshape(len(t), -1)
    area = cumulative_trapezoid(xs * omega[:, None], t, axis=0, initial=0.0)  # integral of x dpsi
    lo, hi = np.clip(psi - np.pi, psi[0], psi[-1]), np.clip(psi + np.pi, psi[0], psi[-1])
    span = hi - lo
    out = np.stack([(np.interp(hi, psi, a) - np.interp(lo, psi, a)) for a in area.T], axis=1) / span[:, None]
    return out.reshape(x.shape)


def rotor_effective_wind(system: RotorSystem, time, rotor_speed, generator_torque, pitch, *,
                         cutoff: float | None = None, azimuth_average: bool = True,
                         where: str = "rotor_effective_wind") -> WindTimeSeries:
    r"""The rotor-effective wind speed $v(t)$ of measured signals (module docstring).

    Args:
        system: the turbine's system (its rotor, drivetrain and BEM set-up).
        time: sample times, s, shape (n,), uniformly spaced, n >= 16.
        rotor_speed: $\Omega$, rad/s, shape (n,).
        generator_torque: $T_g$ on the high-speed shaft, N m, shape (n,).
        pitch: collective pitch $\beta$, rad, shape (n,) (the blades' mean).
        cutoff: the zero-phase low-pass's corner frequency, Hz, below the Nyquist frequency
            (default: :data:`CUTOFF_PER_ROTOR_FREQUENCY` x the mean rotor frequency).
        azimuth_average: average over one revolution first (:func:`revolution_average`;
            off: the low-pass alone, for an estimate that resolves changes within a
            revolution, a fault's 1P included).
        where: what the signals are, for messages (the record's file).

    Returns:
        A :class:`jaxrotor.wind.WindTimeSeries` of $v$, m/s, at the given times decimated
        to :data:`SAMPLES_PER_CUTOFF` x ``cutoff`` per second (linear in between).

    Raises:
        InputError: signals of different lengths, too short, not finite or not uniformly
            sampled; a cutoff at or above the Nyquist frequency; a sample whose torque no
            wind speed on :data:`WIND_GRID` gives (the message names its time).
    """
    t = np.asarray(time, float)
    signals = {"rotor_speed": np.asarray(rotor_speed, float), "generator_torque": np.asarray(generator_torque, float),
               "pitch": np.asarray(pitch, float)}
    if t.ndim != 1 or t.size < 16:
        raise check.InputError(f"{where}: the wind estimate needs at least 16 samples, got {t.size}")
    for name, v in signals.items():
        if v.shape != t.shape:
            raise check.InputError(f"{where}: {name} has shape {v.shape}, the time {t.shape}")
        if not np.all(np.isfinite(v)):
            raise check.InputError(f"{where}: {name} at Time = {t[np.flatnonzero(~np.isfinite(v))[0]]:g} s must "
                                   "be finite")
    dt = np.diff(t)
    if not np.allclose(dt, dt[0], rtol=1e-6, atol=1e-9) or dt[0] <= 0:
        raise check.InputError(f"{where}: the wind estimate needs uniformly spaced samples, got steps "
                               f"{dt.min():g}-{dt.max():g} s")
    if np.any(signals["rotor_speed"] <= 0.0):  # before the cutoff, which the mean speed sets
        raise check.InputError(f"{where}: rotor_speed at Time = "
                               f"{t[np.flatnonzero(signals['rotor_speed'] <= 0.0)[0]]:g} s must be positive (a "
                               "parked or reversing rotor has no torque balance to invert)")
    fs = 1.0 / dt[0]
    if cutoff is None:
        cutoff = CUTOFF_PER_ROTOR_FREQUENCY * float(np.mean(signals["rotor_speed"])) / (2.0 * np.pi)
    if not 0 < cutoff < 0.5 * fs:
        raise check.InputError(f"{where}: the wind estimate's cutoff {cutoff:g} Hz must lie in (0, {0.5 * fs:g}) Hz "
                               "(the record's Nyquist frequency)")
    values = np.stack(list(signals.values()), axis=1)
    if azimuth_average:
        values = revolution_average(t, signals["rotor_speed"], values)
    omega, tg, beta = (_low_pass(v, fs, cutoff) for v in values.T)
    omega_dot = np.gradient(omega, t)
    keep = slice(None, None, max(1, int(fs / (SAMPLES_PER_CUTOFF * cutoff))))  # what the low-pass leaves
    t, omega, omega_dot, tg, beta = t[keep], omega[keep], omega_dot[keep], tg[keep], beta[keep]
    aero_torque = rotor_inertia(system) * omega_dot + float(system.turbine.drivetrain.gearbox_ratio) * tg
    _, cq, _ = performance_splines(system)
    radius = float(system.turbine.rotor.tip_radius)
    rho = float(system.turbine.environment.air_density)
    v = WIND_GRID[None, :]
    tsr = omega[:, None] * radius / v
    lo, hi = cq.get_knots()[0][[0, -1]]
    curve = 0.5 * rho * np.pi * radius**3 * v**2 * cq.ev(np.clip(tsr, lo, hi), np.broadcast_to(beta[:, None],
                                                                                                tsr.shape))
    curve = np.where((tsr >= lo) & (tsr <= hi), curve, np.nan)
    below = curve[:, :-1] <= aero_torque[:, None]
    crossing = below & (curve[:, 1:] > aero_torque[:, None])
    found = crossing.any(axis=1)
    if not found.all():
        i = int(np.flatnonzero(~found)[0])
        raise check.InputError(
            f"{where}: at Time = {t[i]:g} s no wind speed of {WIND_GRID[0]:g}-{WIND_GRID[-1]:g} m/s gives the "
            f"aerodynamic torque {aero_torque[i] / 1e3:.4g} kN m of the torque balance (rotor speed "
            f"{omega[i] * 30 / np.pi:.4g} rpm, pitch {np.rad2deg(beta[i]):.3g} deg): not this turbine's record, or a "
            "stalled or parked rotor")
    k = np.argmax(crossing, axis=1)
    rows = np.arange(t.size)
    c0, c1 = curve[rows, k], curve[rows, k + 1]
    speed = WIND_GRID[k] + (aero_torque - c0) / (c1 - c0) * (WIND_GRID[k + 1] - WIND_GRID[k])
    return WindTimeSeries(t, speed)
