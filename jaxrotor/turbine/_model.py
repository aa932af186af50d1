"""The turbine data model: validated ``equinox.Module`` pytrees, SI units throughout.

Every array field is a leaf that ``jax.grad`` can differentiate and ``jax.vmap`` can
batch; integers, flags and names are static. Construction from concrete values validates
the data and raises :class:`jaxrotor.InputError` naming the field and the value.
"""

from __future__ import annotations

import warnings

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from .. import _validate as check
from ..errors import UndefinedCoefficientsWarning
from ._airfoil import PolarTable


def _f(x):
    return jnp.asarray(x, dtype=float)


class AeroBlade(eqx.Module):
    """Aerodynamic blade definition at the BEM sections (AeroDyn blade nodes).

    Attributes:
        radius: distance of each section from the rotor apex, m, shape (n,), increasing
            (AeroDyn ``BlSpn`` + hub radius).
        chord: chord length, m, shape (n,), > 0.
        twist: aerodynamic twist, rad, shape (n,); positive twist lowers the angle of
            attack (AeroDyn and CCBlade sign convention).
        polars: the section polars, one row per section.
    """

    radius: Float[Array, " n"]
    chord: Float[Array, " n"]
    twist: Float[Array, " n"]
    polars: PolarTable

    def __init__(self, radius, chord, twist, polars: PolarTable):
        self.radius = _f(radius)
        self.chord = _f(chord)
        self.twist = _f(twist)
        self.polars = polars

    def __check_init__(self):
        owner = "AeroBlade"
        check.same_shape(owner, radius=self.radius, chord=self.chord, twist=self.twist)
        check.increasing(owner, "radius", self.radius)
        check.positive(owner, "chord", self.chord)
        check.finite(owner, "twist", self.twist)
        if len(self.polars.names) != self.radius.shape[0]:
            raise check.InputError(
                f"{owner}.polars: {len(self.polars.names)} sections of polars for "
                f"{self.radius.shape[0]} blade sections"
            )


class StructuralBlade(eqx.Module):
    r"""Structural blade properties at the input stations (ElastoDyn blade file, thesis
    Table C.1).

    Attributes:
        span_fraction: station position as a fraction of the blade length (root 0,
            tip 1), shape (m,), increasing.
        mass_density: mass per unit length, kg/m, shape (m,), > 0.
        flap_stiffness: flapwise bending stiffness EI, N m^2, shape (m,), > 0.
        edge_stiffness: edgewise bending stiffness EI, N m^2, shape (m,), > 0.
        structural_twist: structural twist, rad, shape (m,).
        flap_damping: structural damping ratio of flap modes 1 and 2 (fraction of
            critical, not percent), shape (2,).
        edge_damping: structural damping ratio of edge mode 1, shape (1,).
        flap_mode_1: ElastoDyn mode-shape polynomial of flap mode 1: the coefficients of
            $x^2, \dots, x^6$ ($x$ the span fraction), shape (5,).
        flap_mode_2: the same for flap mode 2, shape (5,).
        edge_mode_1: the same for edge mode 1, shape (5,).
    """

    span_fraction: Float[Array, " m"]
    mass_density: Float[Array, " m"]
    flap_stiffness: Float[Array, " m"]
    edge_stiffness: Float[Array, " m"]
    structural_twist: Float[Array, " m"]
    flap_damping: Float[Array, " 2"]
    edge_damping: Float[Array, " 1"]
    flap_mode_1: Float[Array, " 5"]
    flap_mode_2: Float[Array, " 5"]
    edge_mode_1: Float[Array, " 5"]

    def __init__(
        self,
        span_fraction,
        mass_density,
        flap_stiffness,
        edge_stiffness,
        structural_twist,
        flap_damping=(0.0, 0.0),
        edge_damping=(0.0,),
        flap_mode_1=(0.0,) * 5,
        flap_mode_2=(0.0,) * 5,
        edge_mode_1=(0.0,) * 5,
    ):
        self.span_fraction = _f(span_fraction)
        self.mass_density = _f(mass_density)
        self.flap_stiffness = _f(flap_stiffness)
        self.edge_stiffness = _f(edge_stiffness)
        self.structural_twist = _f(structural_twist)
        self.flap_damping = _f(flap_damping)
        self.edge_damping = _f(edge_damping)
        self.flap_mode_1 = _f(flap_mode_1)
        self.flap_mode_2 = _f(flap_mode_2)
        self.edge_mode_1 = _f(edge_mode_1)

    def __check_init__(self):
        owner = "StructuralBlade"
        check.same_shape(
            owner,
            span_fraction=self.span_fraction,
            mass_density=self.mass_density,
            flap_stiffness=self.flap_stiffness,
            edge_stiffness=self.edge_stiffness,
            structural_twist=self.structural_twist,
        )
        check.increasing(owner, "span_fraction", self.span_fraction)
        check.in_range(owner, "span_fraction", self.span_fraction, 0.0, 1.0)
        if check.is_concrete(self.span_fraction):
            s = np.asarray(self.span_fraction)
            if s[0] != 0.0 or s[-1] != 1.0:
                raise check.InputError(
                    f"{owner}.span_fraction: must run from 0 (root) to 1 (tip), got "
                    f"{s[0]!r}..{s[-1]!r}"
                )
        check.positive(owner, "mass_density", self.mass_density)
        check.positive(owner, "flap_stiffness", self.flap_stiffness)
        check.positive(owner, "edge_stiffness", self.edge_stiffness)
        check.finite(owner, "structural_twist", self.structural_twist)
        check.in_range(owner, "flap_damping", self.flap_damping, 0.0, 1.0)
        check.in_range(owner, "edge_damping", self.edge_damping, 0.0, 1.0)


class Rotor(eqx.Module):
    """Rotor geometry and hub.

    Attributes:
        n_blades: number of blades (static).
        hub_radius: rotor apex to blade root, m.
        tip_radius: rotor apex to blade tip, m.
        precone: blade cone angle, rad (stored; the BEM assumes 0, as the thesis does).
        shaft_tilt: rotor shaft tilt, rad (ElastoDyn sign; stored, thesis sets 0).
        hub_height: height of the rotor centre above ground, m.
        hub_mass: hub mass, kg.
        hub_inertia: hub inertia about the rotor axis, kg m^2.
        overhang: distance from the yaw (tower) axis to the rotor apex along the shaft, m
            (ElastoDyn's ``OverHang``: negative for an upwind rotor). The apex lies
            ``overhang cos(shaft_tilt)`` downwind of the tower axis, where a turbulent
            field's frozen turbulence reaches the rotor (InflowWind samples the blades
            there; :func:`jaxrotor.system.section_wind`).
    """

    n_blades: int = eqx.field(static=True)
    hub_radius: Float[Array, ""]
    tip_radius: Float[Array, ""]
    precone: Float[Array, ""]
    shaft_tilt: Float[Array, ""]
    hub_height: Float[Array, ""]
    hub_mass: Float[Array, ""]
    hub_inertia: Float[Array, ""]
    overhang: Float[Array, ""]

    def __init__(self, n_blades, hub_radius, tip_radius, precone=0.0, shaft_tilt=0.0,
                 hub_height=84.2876, hub_mass=0.0, hub_inertia=0.0, overhang=0.0):
        self.n_blades = int(n_blades)
        self.hub_radius = _f(hub_radius)
        self.tip_radius = _f(tip_radius)
        self.precone = _f(precone)
        self.shaft_tilt = _f(shaft_tilt)
        self.hub_height = _f(hub_height)
        self.hub_mass = _f(hub_mass)
        self.hub_inertia = _f(hub_inertia)
        self.overhang = _f(overhang)

    def __check_init__(self):
        owner = "Rotor"
        if self.n_blades < 1:
            raise check.InputError(f"{owner}.n_blades: must be >= 1, got {self.n_blades}")
        check.nonnegative(owner, "hub_radius", self.hub_radius)
        check.positive(owner, "tip_radius", self.tip_radius)
        if check.is_concrete((self.hub_radius, self.tip_radius)) and not self.hub_radius < self.tip_radius:
            raise check.InputError(
                f"{owner}: hub_radius ({float(self.hub_radius)}) must be below tip_radius "
                f"({float(self.tip_radius)})"
            )
        check.in_range(owner, "precone", self.precone, -np.pi / 2, np.pi / 2)
        check.in_range(owner, "shaft_tilt", self.shaft_tilt, -np.pi / 2, np.pi / 2)
        check.positive(owner, "hub_height", self.hub_height)
        check.nonnegative(owner, "hub_mass", self.hub_mass)
        check.nonnegative(owner, "hub_inertia", self.hub_inertia)
        check.finite(owner, "overhang", self.overhang)

    @property
    def apex_x(self):
        """Downwind position of the rotor apex from the tower axis, m:
        ``overhang cos(shaft_tilt)`` (InflowWind's x of the hub)."""
        return self.overhang * jnp.cos(self.shaft_tilt)

    @property
    def blade_length(self):
        """Blade length from root to tip, m."""
        return self.tip_radius - self.hub_radius


class Drivetrain(eqx.Module):
    """Drivetrain (ElastoDyn).

    Attributes:
        gearbox_ratio: high-speed / low-speed shaft speed, dimensionless.
        gearbox_efficiency: fraction (1 = lossless).
        generator_inertia: generator inertia about the high-speed shaft, kg m^2.
        torsional_stiffness: drivetrain torsional stiffness, N m/rad (``inf``: rigid).
        torsional_damping: drivetrain torsional damping, N m/(rad/s).
    """

    gearbox_ratio: Float[Array, ""]
    gearbox_efficiency: Float[Array, ""]
    generator_inertia: Float[Array, ""]
    torsional_stiffness: Float[Array, ""]
    torsional_damping: Float[Array, ""]

    def __init__(self, gearbox_ratio, gearbox_efficiency=1.0, generator_inertia=0.0,
                 torsional_stiffness=np.inf, torsional_damping=0.0):
        self.gearbox_ratio = _f(gearbox_ratio)
        self.gearbox_efficiency = _f(gearbox_efficiency)
        self.generator_inertia = _f(generator_inertia)
        self.torsional_stiffness = _f(torsional_stiffness)
        self.torsional_damping = _f(torsional_damping)

    def __check_init__(self):
        owner = "Drivetrain"
        check.positive(owner, "gearbox_ratio", self.gearbox_ratio)
        check.in_range(owner, "gearbox_efficiency", self.gearbox_efficiency, 1e-6, 1.0)
        check.nonnegative(owner, "generator_inertia", self.generator_inertia)
        if check.is_concrete(self.torsional_stiffness) and not float(self.torsional_stiffness) > 0:
            raise check.InputError(
                f"Drivetrain.torsional_stiffness: must be > 0, got {float(self.torsional_stiffness)!r}"
            )
        check.nonnegative(owner, "torsional_damping", self.torsional_damping)

    @property
    def rotor_equivalent_generator_inertia(self):
        """Generator inertia referred to the low-speed shaft, $N^2 J_{gen}$ ($N$ the
        gearbox ratio), kg m^2."""
        return self.gearbox_ratio**2 * self.generator_inertia


class TorqueController(eqx.Module):
    r"""Simple variable-speed generator torque law (ServoDyn ``VSContrl = 1``).

    Region 2: $T = k \omega^2$ below rated generator speed; region 3: constant rated
    torque; a linear region 2 1/2 between them (:func:`jaxrotor.control.generator_torque`).
    All on the high-speed shaft.

    Attributes:
        region2_gain: $k$, N m/(rad/s)^2 (ServoDyn ``VS_Rgn2K`` is in N m/rpm^2).
        rated_generator_speed: rated generator speed, rad/s.
        rated_generator_torque: rated generator torque, N m.
        slip: rated slip in region 2 1/2, fraction (ServoDyn ``VS_SlPc`` is percent).
        generator_efficiency: electrical / mechanical power, fraction.
    """

    region2_gain: Float[Array, ""]
    rated_generator_speed: Float[Array, ""]
    rated_generator_torque: Float[Array, ""]
    slip: Float[Array, ""]
    generator_efficiency: Float[Array, ""]

    def __init__(self, region2_gain, rated_generator_speed, rated_generator_torque,
                 slip=1e-7, generator_efficiency=1.0):
        self.region2_gain = _f(region2_gain)
        self.rated_generator_speed = _f(rated_generator_speed)
        self.rated_generator_torque = _f(rated_generator_torque)
        self.slip = _f(slip)
        self.generator_efficiency = _f(generator_efficiency)

    def __check_init__(self):
        owner = "TorqueController"
        check.nonnegative(owner, "region2_gain", self.region2_gain)
        check.positive(owner, "rated_generator_speed", self.rated_generator_speed)
        check.nonnegative(owner, "rated_generator_torque", self.rated_generator_torque)
        check.in_range(owner, "slip", self.slip, 0.0, 1.0)
        check.in_range(owner, "generator_efficiency", self.generator_efficiency, 1e-6, 1.0)


class Environment(eqx.Module):
    """Fluid and gravity.

    Attributes:
        air_density: air density, kg/m^3.
        kinematic_viscosity: kinematic viscosity of air, m^2/s.
        gravity: gravitational acceleration, m/s^2.
        speed_of_sound: m/s (OpenFAST ``SpdSound``; default 340.3 m/s, ISA at sea level);
            used for the tip Mach number validity monitor (the polars are incompressible).
    """

    air_density: Float[Array, ""]
    kinematic_viscosity: Float[Array, ""]
    gravity: Float[Array, ""]
    speed_of_sound: Float[Array, ""]

    def __init__(self, air_density=1.225, kinematic_viscosity=1.4639e-5, gravity=9.80665, speed_of_sound=340.3):
        self.air_density = _f(air_density)
        self.kinematic_viscosity = _f(kinematic_viscosity)
        self.gravity = _f(gravity)
        self.speed_of_sound = _f(speed_of_sound)

    def __check_init__(self):
        check.positive("Environment", "air_density", self.air_density)
        check.positive("Environment", "kinematic_viscosity", self.kinematic_viscosity)
        check.nonnegative("Environment", "gravity", self.gravity)
        check.positive("Environment", "speed_of_sound", self.speed_of_sound)


class Turbine(eqx.Module):
    """A horizontal-axis wind turbine rotor-blade system (all blades identical).

    Attributes:
        name: label (static).
        rotor: the rotor geometry and hub (:class:`Rotor`).
        aero_blade: the BEM sections (:class:`AeroBlade`).
        structural_blade: the structural stations (:class:`StructuralBlade`), or None
            for an aerodynamics-only turbine.
        drivetrain: the drivetrain (:class:`Drivetrain`), or None.
        controller: the generator torque law (:class:`TorqueController`), or None.
        environment: air and gravity (:class:`Environment`).
    """

    name: str = eqx.field(static=True)
    rotor: Rotor
    aero_blade: AeroBlade
    structural_blade: StructuralBlade | None
    drivetrain: Drivetrain | None
    controller: TorqueController | None
    environment: Environment

    def __check_init__(self):
        if check.is_concrete((self.aero_blade.radius, self.rotor.hub_radius, self.rotor.tip_radius)):
            r = np.asarray(self.aero_blade.radius)
            rh, rt = float(self.rotor.hub_radius), float(self.rotor.tip_radius)
            if r[0] < rh - 1e-9 or r[-1] > rt + 1e-9:
                raise check.InputError(
                    f"Turbine({self.name!r}).aero_blade.radius: sections must lie between the hub "
                    f"radius {rh} m and the tip radius {rt} m, got {r[0]!r}..{r[-1]!r} m"
                )


class OperatingPoint(eqx.Module):
    """A steady operating point.

    Zero wind is a valid state (a rotor idling or motored in still air): its loads are
    defined, its rotor coefficients (``cp``, ``ct``, ``cq``, ``tsr``, normalised by the
    wind speed) are not, and :func:`jaxrotor.rotor_performance` returns them as NaN.
    Building such a point from concrete values warns once with that message.

    Attributes:
        wind_speed: free-stream wind speed normal to the rotor, m/s, >= 0, any batch
            shape.
        rotor_speed: rotor speed, rad/s (any sign; 0 for a parked rotor, negative for a
            rotor turning backwards), same batch shape.
        pitch: collective blade pitch, rad (positive towards feather), same batch shape.
    """

    wind_speed: Float[Array, "*batch"]
    rotor_speed: Float[Array, "*batch"]
    pitch: Float[Array, "*batch"]

    def __init__(self, wind_speed, rotor_speed, pitch=0.0):
        self.wind_speed = _f(wind_speed)
        self.rotor_speed = _f(rotor_speed)
        self.pitch = _f(pitch)

    def __check_init__(self):
        check.nonnegative("OperatingPoint", "wind_speed", self.wind_speed)
        check.finite("OperatingPoint", "rotor_speed", self.rotor_speed)
        check.finite("OperatingPoint", "pitch", self.pitch)
        if check.is_concrete(self.wind_speed) and np.any(np.asarray(self.wind_speed) == 0.0):
            warnings.warn(
                "OperatingPoint.wind_speed = 0 m/s: the loads are defined, the rotor coefficients "
                "(cp, ct, cq, tsr) are not and are returned as NaN", UndefinedCoefficientsWarning, stacklevel=3)

    @classmethod
    def from_rpm_deg(cls, wind_speed, rotor_speed_rpm, pitch_deg=0.0):
        """Build from the units people quote: m/s, rpm, degrees.

        Args:
            wind_speed: m/s.
            rotor_speed_rpm: rpm.
            pitch_deg: deg.

        Returns:
            The :class:`OperatingPoint` (SI, rad, rad/s).
        """
        return cls(wind_speed, np.asarray(rotor_speed_rpm) * np.pi / 30.0, np.radians(pitch_deg))
