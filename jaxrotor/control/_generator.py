r"""A DC generator on the high-speed shaft (thesis ch. 6.1, Eqs. 6.1-6.2) and the region-2
torque gain from the rotor's Cp surface (thesis ch. 6.2, Eq. 6.3).

The generator (thesis Fig. 6.1): speed $\omega = N \Omega$ ($N$ the gearbox ratio, $\Omega$
the rotor speed), current $I$, terminal voltage $V$,

$$J \dot\omega = -K_f\, \omega + T_m - K_t\, I \quad (6.1), \qquad
V = K_b\, \omega - R\, I - L\, \frac{dI}{dt} \quad (6.2),$$

$T_m$ the mechanical torque the gearbox delivers to the high-speed shaft, $J$ the generator
inertia, $K_t$ the torque constant, $K_b$ the back-emf constant ($K_t = K_b$ in SI for an
ideal DC machine), $K_f$ the friction (windage) coefficient, $R$ and $L$ the armature
resistance and inductance.

**The generator inertia is the drivetrain's.** $J$ is
:attr:`jaxrotor.turbine.Drivetrain.generator_inertia` (ElastoDyn ``GenIner``), which the
rotor-blade model already carries on the rotor as $N^2 J$ (rigid drivetrain,
:func:`jaxrotor.system.prepare`). So Eq. 6.1 is not integrated again: the generator's
reaction torque on the shaft, $T_g = T_m - J\dot\omega$ (the ``GenTq`` of a simulation),
is what the generator takes from the rotor, and Eq. 6.1 reads

$$T_g = K_t\, I + K_f\, \omega .$$

**Two uses.**

* One-way, as in the thesis (ch. 6.3: "the generator torque, speed and acceleration are
  determined from the rotor-blade model"): :func:`dc_generator_outputs` turns the torque,
  speed and acceleration of a finished rotor-blade solution (the torque law's $T_g$) into
  $I = (T_g - K_f \omega)/K_t$, $\dot I = (\dot T_g - K_f \dot\omega)/K_t$ and $V$ from
  Eq. 6.2. Nothing acts back on the rotor.
* Two-way (``DCGenerator(coupled=True)``): the current is a state. The load is a
  converter that sets the terminal voltage with a PI current controller tuned by internal
  model control, $V = K_b \omega - k_p e - k_i \int e$ with $e = I_{ref} - I$,
  $k_p = L/\tau$, $k_i = R/\tau$: with Eq. 6.2 the armature obeys
  $L \dot I + R I = k_p e + k_i \int e$, whose zero cancels the armature pole, so that
  the closed loop is exactly first order,

  $$\frac{I}{I_{ref}} = \frac{1}{1 + \tau s}, \qquad \frac{dI}{dt} = \frac{I_{ref} - I}{\tau}$$

  (:func:`current_rate`; the integrator state is then a function of $I$ and needs no
  state of its own; the system carries the lag $I - I_{ref}$ as its state,
  :class:`jaxrotor.system.SystemState`). The torque law sets the reference,
  $I_{ref} = (T_{ref}(\omega) - K_f \omega)/K_t$ (:func:`current_reference`;
  $T_{ref}$ the region 2 $k\omega^2$ / region 3 constant law,
  :func:`jaxrotor.control.generator_torque`), and the generator torque
  $T_g = K_t I + K_f \omega$ (:func:`dc_generator_torque`) acts back on the rotor. In
  steady state $I = I_{ref}$: $T_g = T_{ref}$ and the two uses agree.

Power balance (both uses, exact at every instant): the shaft power
$T_g \omega = K_f \omega^2 + K_b \omega I$, and $K_b \omega I = V I + R I^2 + L I \dot I$
(friction, copper loss, magnetic energy rate and the electrical power delivered).

??? cite "References"

    - D. Ju, "Modeling of a Wind Turbine Rotor-Blade System and its Applications", PhD
      thesis, University of Calgary, 2017, doi:10.11575/PRISM/26945 (ch. 6.1-6.2,
      Eqs. 6.1-6.3).
    - L. Harnefors, H.-P. Nee, "Model-based current control of AC machines using the
      internal model control method", IEEE Transactions on Industry Applications 34 (1998)
      133-141 (the IMC tuning $k_p = L/\tau$, $k_i = R/\tau$ of the current loop).
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
from jaxtyping import Array, Float

from .. import _validate as check
from ..turbine import TorqueController, Turbine

#: Rated terminal voltage of :meth:`DCGenerator.rated`, V: a round figure of the low-voltage
#: DC class (IEC 60038: up to 1500 V DC), of the order of large industrial DC machines
#: (0.7-1.2 kV); the thesis gives none.
RATED_VOLTAGE = 1000.0
#: Friction and windage loss at rated speed, as a fraction of the rated shaft power
#: (:meth:`DCGenerator.rated`); the rest of the deck's ``1 - GenEff`` is copper loss.
FRICTION_LOSS = 0.01
#: Armature time constant $L/R$ of :meth:`DCGenerator.rated`, s (large DC machines: tens of
#: ms).
ARMATURE_TIME_CONSTANT = 0.05
#: Closed-loop time constant $\tau$ of the converter's current loop, s
#: (:meth:`DCGenerator.rated`): a torque response of tens of ms, the order of wind-turbine
#: converters' torque control, faster than the rotor's and the blades' dynamics (reduced
#: model up to ~4 Hz). Its cost with the explicit default solver (Tsit5): the stability
#: limit $h \lesssim 3.5 \tau$ = 70 ms binds in steady operation, where the torque law alone
#: takes ~100 ms steps (measured, 80 s at 12 m/s and 15 deg pitch: 1416 steps two-way
#: against 771 with the torque law alone or the one-way model). A larger $\tau$ is cheaper.
CURRENT_TIME_CONSTANT = 0.02


class DCGenerator(eqx.Module):
    r"""DC generator constants (module docstring; SI, all on the high-speed shaft).

    A pytree of scalar arrays: differentiable in every constant, ``vmap``-able. Its
    inertia is the drivetrain's ``generator_inertia`` (not held here: it is counted once,
    on the rotor).

    Attributes:
        torque_constant: $K_t$, N m/A.
        emf_constant: $K_b$, V s/rad (= $K_t$ for an ideal machine).
        resistance: armature resistance $R$, ohm, >= 0.
        inductance: armature inductance $L$, H, >= 0.
        friction: friction (windage) coefficient $K_f$, N m s/rad, >= 0.
        current_time_constant: closed-loop time constant $\tau$ of the converter's
            current loop, s, > 0 (two-way model only).
        coupled: (static) the two-way model: the current is a state and the generator
            torque $K_t I + K_f \omega$ acts on the rotor. False: the one-way output model
            of the thesis (the torque law acts on the rotor; current and voltage are
            outputs).

    Raises:
        InputError: (at construction) a constant out of range (named).
    """

    torque_constant: Float[Array, ""]
    emf_constant: Float[Array, ""]
    resistance: Float[Array, ""]
    inductance: Float[Array, ""]
    friction: Float[Array, ""]
    current_time_constant: Float[Array, ""]
    coupled: bool = eqx.field(static=True, default=True)

    def __init__(self, torque_constant, emf_constant, resistance, inductance, friction=0.0,
                 current_time_constant=CURRENT_TIME_CONSTANT, coupled=True):
        self.torque_constant = jnp.asarray(torque_constant, float)
        self.emf_constant = jnp.asarray(emf_constant, float)
        self.resistance = jnp.asarray(resistance, float)
        self.inductance = jnp.asarray(inductance, float)
        self.friction = jnp.asarray(friction, float)
        self.current_time_constant = jnp.asarray(current_time_constant, float)
        self.coupled = bool(coupled)

    def __check_init__(self):
        owner = "DCGenerator"
        check.positive(owner, "torque_constant", self.torque_constant)
        check.positive(owner, "emf_constant", self.emf_constant)
        check.nonnegative(owner, "resistance", self.resistance)
        check.nonnegative(owner, "inductance", self.inductance)
        check.nonnegative(owner, "friction", self.friction)
        check.positive(owner, "current_time_constant", self.current_time_constant)

    @classmethod
    def rated(cls, controller: TorqueController, *, rated_voltage=RATED_VOLTAGE, friction_loss=FRICTION_LOSS,
              armature_time_constant=ARMATURE_TIME_CONSTANT, current_time_constant=CURRENT_TIME_CONSTANT,
              coupled: bool = True) -> DCGenerator:
        r"""An ideal DC machine ($K_t = K_b$) sized on a torque law's rated point.

        From the rated speed $\omega_r$ and torque $T_r$ (ServoDyn ``VS_RtGnSp``,
        ``VS_RtTq``) and the efficiency $\eta$ (``GenEff``): rated shaft power
        $P_m = T_r \omega_r$, electrical power $P_e = \eta P_m$ at the rated voltage $V_r$,
        so the rated current $I_r = P_e / V_r$; the losses $(1 - \eta) P_m$ split into
        friction $f P_m = K_f \omega_r^2$ and copper loss $R I_r^2$; then
        $K_t = K_b = (T_r - K_f \omega_r)/I_r$ and $L = R\, t_a$.

        WindPACT 1.5 MW deck (1800 rpm, 8376.58 N m, GenEff 95 %, the defaults below):
        $P_m$ = 1.5789 MW, $P_e$ = 1.5000 MW, $I_r$ = 1500.0 A, $K_f$ = 0.4444 N m s/rad,
        $R$ = 0.02807 ohm, $K_t = K_b$ = 5.5285 V s/rad (back emf 1042.1 V at rated),
        $L$ = 1.404 mH. So $V I = \eta\, T_r \omega_r$ at the rated point, as the deck's
        ``GenPwr``.

        Args:
            controller: the torque law (its rated point and efficiency).
            rated_voltage: $V_r$, V (default :data:`RATED_VOLTAGE`).
            friction_loss: $f$, fraction of $P_m$, in [0, $1 - \eta$] (default
                :data:`FRICTION_LOSS`).
            armature_time_constant: $t_a = L/R$, s, >= 0 (default
                :data:`ARMATURE_TIME_CONSTANT`).
            current_time_constant: $\tau$, s, > 0 (default :data:`CURRENT_TIME_CONSTANT`).
            coupled: the two-way model (see the class).

        Returns:
            The :class:`DCGenerator`.

        Raises:
            InputError: a sizing argument out of range (named).
        """
        owner = "DCGenerator.rated"
        check.positive(owner, "rated_voltage", rated_voltage)
        check.nonnegative(owner, "armature_time_constant", armature_time_constant)
        eta = controller.generator_efficiency
        if check.is_concrete((friction_loss, eta)):
            check.in_range(owner, "friction_loss", friction_loss, 0.0, 1.0 - float(eta))
        w_r, t_r = controller.rated_generator_speed, controller.rated_generator_torque
        p_m = t_r * w_r
        current = eta * p_m / rated_voltage
        friction = friction_loss * p_m / w_r**2
        resistance = (1.0 - eta - friction_loss) * p_m / current**2
        k = (t_r - friction * w_r) / current
        return cls(k, k, resistance, armature_time_constant * resistance, friction, current_time_constant,
                   coupled=coupled)


class DCOutputs(eqx.Module):
    """The electrical side of the DC generator at some times.

    Attributes:
        current: armature current $I$, A.
        current_rate: $dI/dt$, A/s.
        voltage: terminal voltage $V$, V (Eq. 6.2).
    """

    current: Float[Array, "..."]
    current_rate: Float[Array, "..."]
    voltage: Float[Array, "..."]

    @property
    def power(self) -> Float[Array, "..."]:
        """Electrical power delivered, $V I$, W."""
        return self.voltage * self.current


def terminal_voltage(generator: DCGenerator, speed, current, current_rate) -> Float[Array, "..."]:
    r"""Eq. 6.2: $V = K_b \omega - R I - L\, dI/dt$.

    Args:
        generator: the constants.
        speed: generator speed $\omega$, rad/s, any shape.
        current: $I$, A, broadcastable.
        current_rate: $dI/dt$, A/s, broadcastable.

    Returns:
        $V$, V.
    """
    g = generator
    return g.emf_constant * speed - g.resistance * current - g.inductance * current_rate


def dc_generator_outputs(generator: DCGenerator, speed, acceleration, torque, torque_rate) -> DCOutputs:
    r"""The one-way (thesis) model: current and voltage from a rotor-blade solution.

    Eq. 6.1 with the generator inertia on the rotor (module docstring):
    $I = (T_g - K_f \omega)/K_t$, $\dot I = (\dot T_g - K_f \dot\omega)/K_t$, and
    Eq. 6.2 for $V$. Pure: works on one instant or a whole time series.

    Args:
        generator: the constants.
        speed: generator speed $\omega$, rad/s (``GenSpeed``), any shape.
        acceleration: $\dot\omega$, rad/s^2 (gearbox ratio x rotor acceleration).
        torque: the generator torque on the shaft $T_g$, N m (``GenTq``: the torque law's).
        torque_rate: $\dot T_g$, N m/s (for a torque law $T(\omega)$:
            $T'(\omega)\, \dot\omega$).

    Returns:
        The :class:`DCOutputs`.
    """
    g = generator
    current = (torque - g.friction * speed) / g.torque_constant
    rate = (torque_rate - g.friction * acceleration) / g.torque_constant
    return DCOutputs(current=current, current_rate=rate, voltage=terminal_voltage(g, speed, current, rate))


def current_reference(generator: DCGenerator, torque_reference, speed) -> Float[Array, "..."]:
    r"""The current the converter is asked for: $I_{ref} = (T_{ref} - K_f \omega)/K_t$.

    So that the generator torque $K_t I + K_f \omega$ equals the torque law's
    $T_{ref}$ once the current has settled.

    Args:
        generator: the constants.
        torque_reference: $T_{ref}$, N m (:func:`jaxrotor.control.generator_torque`).
        speed: $\omega$, rad/s.

    Returns:
        $I_{ref}$, A.
    """
    return (torque_reference - generator.friction * speed) / generator.torque_constant


def current_rate(generator: DCGenerator, current, reference) -> Float[Array, "..."]:
    r"""The closed current loop of the two-way model: $dI/dt = (I_{ref} - I)/\tau$.

    Args:
        generator: the constants.
        current: $I$, A.
        reference: $I_{ref}$, A (:func:`current_reference`).

    Returns:
        $dI/dt$, A/s.
    """
    return (reference - current) / generator.current_time_constant


def dc_generator_torque(generator: DCGenerator, current, speed) -> Float[Array, "..."]:
    r"""The generator's torque on the high-speed shaft, $T_g = K_t I + K_f \omega$ (Eq. 6.1).

    Args:
        generator: the constants.
        current: $I$, A.
        speed: $\omega$, rad/s.

    Returns:
        $T_g$, N m.
    """
    return generator.torque_constant * current + generator.friction * speed


def region2_gain_from_cp(turbine: Turbine, cp_max, tsr_opt) -> Float[Array, ""]:
    r"""The region-2 gain that holds the rotor at its optimum tip-speed ratio (thesis 6.2).

    $T = k \omega^2$ on the high-speed shaft ($\omega = N \Omega$) balances the rotor's
    torque $\tfrac12 \rho \pi R^5 C_{P,max} \Omega^2 / \lambda_{opt}^3$ at
    $\lambda = \lambda_{opt}$ for every wind speed when

    $$k = \frac{\rho \pi R^5 C_{P,max}}{2 \lambda_{opt}^3 N^3}$$

    (N m/(rad/s)^2; ServoDyn's ``VS_Rgn2K`` is this times $(\pi/30)^2$, in N m/rpm^2).
    $C_{P,max}$ and $\lambda_{opt}$ are the rotor's own, e.g. from
    :func:`jaxrotor.aero.optimum_cp` on a :func:`jaxrotor.aero.cp_surface`; that
    optimum is at its pitch, so run region 2 at that pitch. The gearbox efficiency is
    taken as 1, as the torque law acts on the high-speed shaft of a rigid, lossless
    drivetrain here.

    Args:
        turbine: the turbine (tip radius, air density, gearbox ratio).
        cp_max: $C_{P,max}$.
        tsr_opt: $\lambda_{opt}$.

    Returns:
        $k$, N m/(rad/s)^2.

    Raises:
        InputError: no drivetrain, or a non-positive ``cp_max`` / ``tsr_opt``.

    ??? cite "References"

        - D. Ju, "Modeling of a Wind Turbine Rotor-Blade System and its Applications",
          PhD thesis, University of Calgary, 2017, doi:10.11575/PRISM/26945 (Eq. 6.3).
    """
    if turbine.drivetrain is None:
        raise check.InputError(f"Turbine({turbine.name!r}).drivetrain: required for the gearbox ratio, got None")
    check.positive("region2_gain_from_cp", "cp_max", cp_max)
    check.positive("region2_gain_from_cp", "tsr_opt", tsr_opt)
    rho = turbine.environment.air_density
    radius = turbine.rotor.tip_radius
    n = turbine.drivetrain.gearbox_ratio
    return 0.5 * rho * jnp.pi * radius**5 * jnp.asarray(cp_max, float) / (jnp.asarray(tsr_opt, float)**3 * n**3)
