r"""Plausibility bounds for the values of an OpenFAST deck, in one place.

Every bound here is one of two kinds:

* **impossible** -- outside it the value cannot describe a wind-turbine rotor (or the module
  that reads it, ElastoDyn, AeroDyn, ServoDyn, rejects it). The reader raises
  :class:`~jaxrotor.errors.InputError`.
* **unusual** -- the value is possible, but no modern rotor (1-15 MW and small research
  rotors alike) has it; most often it is a typo, a unit slip (radians for degrees, a
  fraction for a percentage) or a swapped column. The reader warns with
  :class:`~jaxrotor.errors.PlausibilityWarning` and goes on.

The reader (:func:`jaxrotor.turbine.load_openfast` and the ``read_*`` functions of
:mod:`jaxrotor.turbine`) applies them to the values as written in the deck and names the
file, the line, the deck field and the value in its message; the data model's own checks
(``__check_init__``) stay as they are, for pytrees built in Python.

Bounds and their physical basis
-------------------------------
Blade geometry (AeroDyn blade file; $c$ chord, $R$ = ``TipRad``, $L$ = blade length,
$B$ = ``NumBl``):

* ``BlChord``: impossible if $\le 0$ (AeroDyn's own check) or $> L$: BEM strip theory and
  the beam model treat the blade as slender; a section wider than the blade is long is no
  blade. Unusual if $B c / R$ > :data:`SOLIDITY_CHORD_MAX` = 0.6: Schmitz' optimum
  rotor (wake rotation included) has its widest chord

  $$\frac{B c_{max}}{R} = \frac{16 \pi \max_x \big[x \sin^2(\arctan(1/x) / 3)\big]}{C_l \lambda}
  = \frac{3.49}{C_l \lambda}$$

  (at $\lambda_r = 0.75$), 0.58 for a design lift coefficient $C_l = 1$ and a design
  tip-speed ratio $\lambda = 6$, the lowest of electricity-producing rotors; real blades
  are narrower still because the root chord is capped for transport ($B c_{max} / R$ =
  0.24 WindPACT 1.5 MW, 0.22 NREL 5 MW, 0.14 IEA 15 MW, 0.16 BAR 10, about 0.3 for the
  two-bladed NREL Phase VI). A twist column (degrees) read as chords gives ~1 (0.95 for
  the bundled deck).
* ``BlTwist`` (deg): impossible above 90 in magnitude: the section's leading edge would face
  downwind of the rotor plane, and its lift would drive the rotor backwards. Unusual above
  45: with $\phi = \frac{2}{3} \arctan(1/\lambda_r)$ (Schmitz), the inflow angle exceeds
  45 deg only inboard of the local speed ratio $\lambda_r = 0.41$, where no real blade is
  twisted that far (root twists are 11-20 deg).
* ``BlSpn``: must start at 0 and increase (AeroDyn); the last node must reach ``TipRad``:
  ``HubRad + BlSpn(last)`` above ``TipRad`` is impossible (a node outside the rotor disc);
  short of it by more than :data:`TIP_GAP_UNUSUAL` (0.5 % of $L$) is unusual and by more
  than :data:`TIP_GAP_IMPOSSIBLE` (10 %) impossible: the aerodynamic and the structural
  files would describe different blades (the outer tenth of the radius sweeps a fifth of
  the disc and carries about that share of the power).
* ``t_c`` (AeroDyn blade file) and ``RelThickness`` (polar file), thickness/chord where
  given: impossible below 0 (AeroDyn's check), unusual above 1 (thicker than the circle of
  the chord's diameter, the thickest section a blade has: its root cylinder). 0 marks "not
  given" in AeroDyn blade files and is skipped.
* ``HubRad``: impossible below 0 or at/above ``TipRad`` (ElastoDyn); unusual above
  :data:`HUB_RADIUS_FRACTION_MAX` = 0.25 ``TipRad``: the inner quarter of the disc sweeps 6 %
  of the area and real hubs end at 2-15 % of the tip radius.
* Hub height ``TowerHt`` + ``Twr2Shft`` + ``OverHang`` $\sin$(``ShftTilt``): impossible at or below
  ``TipRad`` (ElastoDyn: the tip would strike the ground).

Airfoil polars (AirfoilInfo file):

* ``Alpha``: strictly increasing, from -180 to 180 deg (AeroDyn's full-circle tables).
* ``Cl``: impossible if $|C_l|$ > :data:`CL_IMPOSSIBLE` = 6: the largest lift measured on
  unblown two-dimensional sections, multi-element high-lift ones included, is about 4.5;
  wind-turbine airfoils reach 1.2-2.2 and flat-plate post-stall values are below 1.3.
  Unusual above :data:`CL_UNUSUAL` = 3, beyond any single-element airfoil.
* ``Cd``: impossible below 0 (a steady two-dimensional section cannot produce thrust
  from the free stream: the wake always carries a momentum deficit) or above
  :data:`CD_IMPOSSIBLE` = 6; unusual above :data:`CD_UNUSUAL` = 3: the largest
  two-dimensional drag is ~2.0 for a flat plate normal to the flow and ~2.3 for a concave
  plate, on a frontal height of at most ~1.4 chords.
* ``Cm`` (where read): impossible if $|C_m|$ > 3, unusual above 1 (the quarter-chord
  moment is the normal force, $|C_n| <$ ~2.3, times a lever arm of at most 3/4 chord; real
  polars stay within ~0.6).

Structural blade (ElastoDyn blade file; $m$ = ``BMassDen``, $EI$ = ``FlpStff`` or
``EdgStff``, $c$ = the widest ``BlChord`` of the AeroDyn blade):

* ``BlFract``: 0 to 1, increasing (ElastoDyn). ``StrcTwst``: impossible outside
  (-180, 180] deg (ElastoDyn), unusual above 45 deg in magnitude (as ``BlTwist``).
* ``BMassDen``: impossible if $\le 0$ (ElastoDyn) or > :data:`RHO_STEEL` $c^2$: a solid
  steel bar filling the square of the widest chord, heavier than any section can be.
  Unusual above :data:`RHO_LAMINATE` $c^2$: a solid glass-fibre laminate bar of that size;
  blades are hollow shells (the heaviest station is 192 $c^2$ in the bundled WindPACT
  deck, its root flange; 37 in NREL 5 MW, 96 in IEA 15 MW, 79 in BAR 10).
* ``FlpStff``, ``EdgStff``: impossible if $\le 0$ (ElastoDyn) or > :data:`E_STEEL`
  $c^4 / 12$: a solid steel square section of side $c$. Unusual above :data:`E_GLASS`
  $c^4 / 12$, the same section in solid glass-fibre laminate (the stiffest stations of
  real blades, thin-walled root cylinders, are 24-100 times below it).
* $EI / m$ (stiffness per unit mass, m^2/s^2) $= (E / \rho)\, r_g^2$ with $r_g$ the
  radius of gyration of the section: impossible above :data:`SPECIFIC_MODULUS_MAX`
  $(c/2)^2$ (no material is stiffer per mass than high-modulus carbon fibre, 2e8 m^2/s^2,
  and no section of width $c$ has $r_g > c / 2$); unusual above
  :data:`EI_PER_MASS_UNUSUAL` $c^2$ (= 1.5e7 $c^2$; real blades reach 0.9e6-1.8e6
  $c^2$); impossible below
  :data:`EI_PER_MASS_MIN` = 1 m^2/s^2 (structural material no more compliant per mass than
  wood, 1e7 m^2/s^2, carrying at most ten times its mass as non-structural mass, on a
  radius of gyration of at least 1 mm). A mass column swapped with a stiffness column
  gives 1e-7..1e-4 here, real blades 1e3..1e8.
* ``BldFlDmp``, ``BldEdDmp`` (percent of critical): impossible outside [0, 100]; unusual
  above :data:`DAMPING_PERCENT_UNUSUAL` = 20 % (composite blades have 0.5-6 %).
* ``BldFl1Sh``, ``BldFl2Sh``, ``BldEdgSh`` ($x^2, \dots, x^6$): must sum to 1 within
  :data:`MODE_SHAPE_SUM_TOL` = 0.0015, ElastoDyn's own tolerance (``ValidateModeShapeCoeffs``):
  the mode shapes are normalised to a unit tip deflection.
* ``AdjBlMs``, ``AdjFlSt``, ``AdjEdSt``: impossible if <= 0; unusual outside [0.5, 2]
  (tuning factors correct a model by some per cent, not by a factor of two).

Hub, drivetrain and generator, against the rotor they carry ($J_b$ the blades' inertia
about the shaft, $M_b$ their mass, from ``BMassDen``): ``HubMass`` above $10 M_b$
(real hubs: 0.2-1.2 $M_b$), ``HubIner`` above $J_b$ (real: 0.1-1.2 %), ``GBRatio``$^2$
``GenIner`` above $10 J_b$ (real: 0.5 % in the direct-drive IEA 15 MW to 2.3 $J_b$ in
NREL 2.8-127), ``GBRatio`` above 200 and a hub height above 300 m are unusual; with
``DrTrDOF`` on, a drivetrain torsional frequency
$\sqrt{k (1/J_r + 1/J_g)} / 2\pi$ ($k$ = ``DTTorSpr``, $J_r = J_b$ + ``HubIner``,
$J_g$ = ``GBRatio``$^2$ ``GenIner``) above 300 Hz (real: 0.7-31 Hz) and a damping ratio
$d / \big(2 \sqrt{k J_r J_g / (J_r + J_g)}\big)$ ($d$ = ``DTTorDmp``) above 1 (real:
1-11 %) are unusual. The rated generator speed sets the tip speed
``VS_RtGnSp`` / ``GBRatio`` $\times$ ``TipRad``: impossible at or above the speed of sound
(340 m/s, the polars and BEM are incompressible), unusual above 120 m/s (real:
60-100 m/s); a rated power ``VS_RtTq`` $\times$ ``VS_RtGnSp`` above the rotor's Betz
limit at 30 m/s is unusual. ``Gravity`` outside [9.7, 9.9] m/s^2 is unusual unless 0.

Rotor, drivetrain, generator, environment: the ranges ElastoDyn and ServoDyn enforce
(``NumBl`` >= 1, ``PreCone`` within +-90 deg, ``ShftTilt`` within +-90 deg, efficiencies in
(0, 100] %, masses, inertias and stiffnesses non-negative), ServoDyn's ``VS_Rgn2K`` $\times$
``VS_RtGnSp``$^2 \le$ ``VS_RtTq`` (with ``VSContrl = 1``), and as unusual: ``NumBl`` above 3
(ElastoDyn's limit; the BEM handles more), ``PreCone`` or ``ShftTilt`` above 15 deg (real
rotors have 0-6 deg; ElastoDyn's small-angle limit), efficiencies below 80 %, air density
outside [0.7, 1.6] kg/m^3 (ISA at 5000 m to -50 degC at sea level) and kinematic viscosity
outside [8e-6, 3e-5] m^2/s (air from -50 to +60 degC, up to 5000 m).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

# --- materials (the extremes a blade can be made of) --------------------------------------
RHO_STEEL = 7850.0  # kg/m^3: the densest structural material in a blade (root inserts, bolts)
RHO_LAMINATE = 2000.0  # kg/m^3: glass-fibre laminate, the bulk of a blade
E_STEEL = 2.1e11  # Pa: the stiffest material in a blade (carbon-fibre laminate is ~1.4e11)
E_GLASS = 4.0e10  # Pa: glass-fibre unidirectional laminate
SPECIFIC_MODULUS_MAX = 2.0e8  # m^2/s^2: E/rho of high-modulus carbon fibre itself

# --- blade geometry -----------------------------------------------------------------------
SOLIDITY_CHORD_MAX = 0.6  # NumBl * chord / TipRad above this is unusual (Schmitz optimum)
TWIST_IMPOSSIBLE_DEG = 90.0
TWIST_UNUSUAL_DEG = 45.0
HUB_RADIUS_FRACTION_MAX = 0.25  # HubRad / TipRad above this is unusual
TIP_GAP_UNUSUAL = 0.005  # AeroDyn blade short of TipRad by this fraction of the length: unusual
TIP_GAP_IMPOSSIBLE = 0.10  # ... by this fraction: the two files describe different blades
TIP_OVERSHOOT_TOL = 1e-9  # m: AeroDyn nodes beyond TipRad by more than this (the model's tolerance)
SPAN_START_TOL = 1e-6  # m: BlSpn(1) must be 0 (AeroDyn), within round-off

# --- polars -------------------------------------------------------------------------------
CL_IMPOSSIBLE = 6.0
CL_UNUSUAL = 3.0
CD_IMPOSSIBLE = 6.0
CD_UNUSUAL = 3.0
CM_IMPOSSIBLE = 3.0
CM_UNUSUAL = 1.0
ALPHA_END_TOL = 1e-6  # rad: how close the table ends must be to -180 and 180 deg (model's)

# --- structure ----------------------------------------------------------------------------
EI_PER_MASS_MIN = 1.0  # m^2/s^2
EI_PER_MASS_UNUSUAL = 1.5e7  # m^2/s^2 per m^2 of (widest chord)^2
DAMPING_PERCENT_UNUSUAL = 20.0
MODE_SHAPE_SUM_TOL = 0.0015  # ElastoDyn's ValidateModeShapeCoeffs
ADJUST_FACTOR_RANGE = (0.5, 2.0)

# --- rotor, drivetrain, generator, environment ----------------------------------------------
ANGLE_UNUSUAL_DEG = 15.0  # PreCone, ShftTilt
EFFICIENCY_UNUSUAL_PERCENT = 80.0
AIR_DENSITY_RANGE = (0.7, 1.6)  # kg/m^3
KINEMATIC_VISCOSITY_RANGE = (8e-6, 3e-5)  # m^2/s
SPEED_OF_SOUND_RANGE = (300.0, 360.0)  # m/s: air from -50 to +50 degC (c = 20.05 sqrt(T / K))
GRAVITY_RANGE = (9.7, 9.9)  # m/s^2: Earth's surface, equator to poles (0 switches gravity off)
HUB_HEIGHT_UNUSUAL = 300.0  # m: the tallest hub heights built are below 200 m
GEARBOX_RATIO_UNUSUAL = 200.0  # geared turbines have 1:50-1:150, direct drives 1
HUB_MASS_PER_BLADES = 10.0  # HubMass above this many times the blades' mass is unusual (real: 0.2-1.2)
GENERATOR_INERTIA_PER_BLADES = 10.0  # GBRatio^2 GenIner vs the blades' inertia (real: 0.005-2.3)
DRIVETRAIN_FREQUENCY_UNUSUAL = 300.0  # Hz: real drivetrains 0.7-31 Hz
TIP_SPEED_IMPOSSIBLE = 340.0  # m/s: the speed of sound at sea level
TIP_SPEED_UNUSUAL = 120.0  # m/s: noise and leading-edge erosion keep real rotors at 60-100 m/s
RATED_WIND_MAX = 30.0  # m/s: above any rated wind speed (real: 10-14 m/s)
BETZ_CP = 16.0 / 27.0

_INF = math.inf


def _g(x: float) -> str:
    return f"{x:.4g}"


@dataclass(frozen=True)
class Bounds:
    """The impossible and unusual ranges of one quantity.

    Attributes:
        unit: unit as the deck writes it ("" for dimensionless).
        lo: impossible below it (at it too when ``lo_open``).
        hi: impossible above it (at it too when ``hi_open``).
        lo_open: ``True``: ``lo`` itself is impossible.
        hi_open: ``True``: ``hi`` itself is impossible.
        warn_lo: unusual below it.
        warn_hi: unusual above it.
        basis: why the impossible bounds hold (a short clause for the message).
        warn_basis: why the unusual bounds hold.
    """

    unit: str = ""
    lo: float = -_INF
    hi: float = _INF
    lo_open: bool = False
    hi_open: bool = False
    warn_lo: float = -_INF
    warn_hi: float = _INF
    basis: str = ""
    warn_basis: str = ""

    def _u(self) -> str:
        return f" {self.unit}" if self.unit and self.unit != "-" else ""

    def expected(self, name: str, kind: str) -> str:
        """The expected range as text, for a message.

        Args:
            name: the deck field, as the text names it.
            kind: ``"impossible"`` or ``"unusual"``: which range to state.

        Returns:
            E.g. ``"0 < HubRad <= 35 m (ElastoDyn requires HubRad >= 0)"``.
        """
        if kind == "impossible":
            lo, hi = self.lo, self.hi
            lo_op = "<" if self.lo_open else "<="
            hi_op = "<" if self.hi_open else "<="
            basis = self.basis
        else:
            # the unusual range: the warning bounds, closed by an impossible bound only where
            # that makes a range of it ("80 <= GBoxEff <= 100 %", not "0 <= BMassDen <= ...")
            lo, hi = self.warn_lo, self.warn_hi
            if hi == _INF and lo > -_INF:
                hi = self.hi
            if lo == -_INF and hi < _INF and self.warn_hi == _INF:
                lo = self.lo
            lo_op = hi_op = "<="
            basis = self.warn_basis
        if lo > -_INF and hi < _INF:
            text = f"{_g(lo)} {lo_op} {name} {hi_op} {_g(hi)}{self._u()}"
        elif lo > -_INF:
            text = f"{name} {'>' if lo_op == '<' else '>='} {_g(lo)}{self._u()}"
        else:
            text = f"{name} {hi_op} {_g(hi)}{self._u()}"
        return f"{text} ({basis})" if basis else text

    def judge(self, value: float) -> str | None:
        """Judge a value.

        Args:
            value: the value, in :attr:`unit`.

        Returns:
            ``"impossible"`` (also for a non-finite value), ``"unusual"`` or ``None``
            (plausible).
        """
        if not math.isfinite(value):
            return "impossible"
        if value < self.lo or (self.lo_open and value == self.lo):
            return "impossible"
        if value > self.hi or (self.hi_open and value == self.hi):
            return "impossible"
        if value < self.warn_lo or value > self.warn_hi:
            return "unusual"
        return None


# --- bounds that do not depend on the blade's size ----------------------------------------
TWIST = Bounds(
    "deg", -TWIST_IMPOSSIBLE_DEG, TWIST_IMPOSSIBLE_DEG, warn_lo=-TWIST_UNUSUAL_DEG, warn_hi=TWIST_UNUSUAL_DEG,
    basis="beyond 90 deg the leading edge faces downwind",
    warn_basis="real blades are twisted 11-20 deg at the root",
)
STRUCTURAL_TWIST = Bounds(
    "deg", -180.0, 180.0, lo_open=True, warn_lo=-TWIST_UNUSUAL_DEG, warn_hi=TWIST_UNUSUAL_DEG,
    basis="ElastoDyn's range", warn_basis="real blades are twisted 11-20 deg at the root",
)
CL = Bounds(
    "", -CL_IMPOSSIBLE, CL_IMPOSSIBLE, warn_lo=-CL_UNUSUAL, warn_hi=CL_UNUSUAL,
    basis="unblown 2-D sections reach |Cl| ~ 4.5 at most",
    warn_basis="single-element airfoils stay below ~2.2",
)
CD = Bounds(
    "", 0.0, CD_IMPOSSIBLE, warn_hi=CD_UNUSUAL,
    basis="a steady 2-D section cannot have negative drag; bluff 2-D bodies reach Cd ~ 2.3 on at most ~1.4 chords",
    warn_basis="a flat plate normal to the flow has Cd ~ 2",
)
CM = Bounds(
    "", -CM_IMPOSSIBLE, CM_IMPOSSIBLE, warn_lo=-CM_UNUSUAL, warn_hi=CM_UNUSUAL,
    basis="|Cn| < ~2.3 times a lever arm of at most 3/4 chord", warn_basis="real polars stay within ~0.6",
)
ALPHA = Bounds("deg", -180.0, 180.0, basis="AeroDyn's full-circle tables")
THICKNESS = Bounds(
    "", 0.0, warn_hi=1.0, basis="thickness cannot be negative",
    warn_basis="no section is thicker than the circle of its chord",
)
DAMPING_PERCENT = Bounds(
    "%", 0.0, 100.0, warn_hi=DAMPING_PERCENT_UNUSUAL, basis="percent of critical damping",
    warn_basis="composite blades have 0.5-6 %",
)
ADJUST_FACTOR = Bounds(
    "", 0.0, lo_open=True, warn_lo=ADJUST_FACTOR_RANGE[0], warn_hi=ADJUST_FACTOR_RANGE[1],
    basis="a factor on a mass or a stiffness", warn_basis="tuning factors correct by some per cent",
)
POSITIVE_MASS_DENSITY = Bounds("kg/m", 0.0, lo_open=True, basis="ElastoDyn requires mass > 0")
POSITIVE_STIFFNESS = Bounds("N m^2", 0.0, lo_open=True, basis="ElastoDyn requires stiffness > 0")
PRECONE = Bounds(
    "deg", -90.0, 90.0, lo_open=True, hi_open=True, warn_lo=-ANGLE_UNUSUAL_DEG, warn_hi=ANGLE_UNUSUAL_DEG,
    basis="ElastoDyn's range", warn_basis="real rotors have 0-6 deg",
)
SHAFT_TILT = Bounds(
    "deg", -90.0, 90.0, warn_lo=-ANGLE_UNUSUAL_DEG, warn_hi=ANGLE_UNUSUAL_DEG,
    basis="ElastoDyn's range", warn_basis="real rotors have 4-6 deg",
)
EFFICIENCY_PERCENT = Bounds(
    "%", 0.0, 100.0, lo_open=True, warn_lo=EFFICIENCY_UNUSUAL_PERCENT,
    basis="a percentage of the input power", warn_basis="real drivetrains and generators exceed 90 %",
)
SLIP_PERCENT = Bounds("%", 0.0, 100.0, basis="a percentage of the rated speed")
AIR_DENSITY = Bounds(
    "kg/m^3", 0.0, lo_open=True, warn_lo=AIR_DENSITY_RANGE[0], warn_hi=AIR_DENSITY_RANGE[1],
    basis="a density", warn_basis="air from 5000 m altitude to -50 degC at sea level",
)
KINEMATIC_VISCOSITY = Bounds(
    "m^2/s", 0.0, lo_open=True, warn_lo=KINEMATIC_VISCOSITY_RANGE[0], warn_hi=KINEMATIC_VISCOSITY_RANGE[1],
    basis="a viscosity", warn_basis="air from -50 to +60 degC, up to 5000 m",
)

SPEED_OF_SOUND = Bounds(
    "m/s", 0.0, lo_open=True, warn_lo=SPEED_OF_SOUND_RANGE[0], warn_hi=SPEED_OF_SOUND_RANGE[1],
    basis="a speed", warn_basis="air from -50 to +50 degC",
)


def nonnegative(unit: str, what: str = "") -> Bounds:
    r"""Bounds $\ge 0$ (a mass, an inertia, a damping, a gain): negative is impossible.

    Args:
        unit: the unit, as the deck writes it.
        what: the basis for the message (default "cannot be negative").

    Returns:
        The :class:`Bounds`.
    """
    return Bounds(unit, 0.0, basis=what or "cannot be negative")


def positive(unit: str, what: str = "") -> Bounds:
    """Bounds $> 0$ (a length, a speed, a ratio, a stiffness).

    Args:
        unit: the unit, as the deck writes it.
        what: the basis for the message (default "must be positive").

    Returns:
        The :class:`Bounds`.
    """
    return Bounds(unit, 0.0, lo_open=True, basis=what or "must be positive")


GRAVITY = Bounds(
    "m/s^2", 0.0, warn_lo=GRAVITY_RANGE[0], warn_hi=GRAVITY_RANGE[1], basis="cannot be negative",
    warn_basis="Earth's surface gravity; 0 switches gravity off",
)
HUB_HEIGHT = Bounds("m", warn_hi=HUB_HEIGHT_UNUSUAL, warn_basis="the tallest hub heights built are below 200 m")
GEARBOX_RATIO = Bounds(
    "-", 0.0, lo_open=True, warn_hi=GEARBOX_RATIO_UNUSUAL, basis="a speed ratio",
    warn_basis="geared turbines have 50-150, direct drives 1",
)


# --- bounds that scale with the blade -------------------------------------------------------
def chord(blade_length: float) -> Bounds:
    r"""``BlChord`` against the blade length: impossible $\le 0$ or above the length.

    Args:
        blade_length: m.

    Returns:
        The :class:`Bounds`, m.
    """
    return Bounds("m", 0.0, blade_length, lo_open=True,
                  basis=f"AeroDyn requires > 0; no section is wider than the blade is long, {_g(blade_length)} m")


def chord_solidity(n_blades: int, tip_radius: float) -> Bounds:
    """``BlChord`` against the rotor: unusual where $B c / R$ exceeds
    :data:`SOLIDITY_CHORD_MAX` (Schmitz' optimum blade).

    Args:
        n_blades: $B$ (``NumBl``).
        tip_radius: $R$ (``TipRad``), m.

    Returns:
        The :class:`Bounds`, m.
    """
    c = SOLIDITY_CHORD_MAX * tip_radius / n_blades
    return Bounds("m", warn_hi=c, warn_basis=(
        f"NumBl x BlChord / TipRad <= {SOLIDITY_CHORD_MAX}, the widest Schmitz-optimum chord of a rotor "
        f"with tip-speed ratio 6; real blades have 0.14-0.3"))


def mass_density(max_chord: float) -> Bounds:
    """``BMassDen`` against the widest chord $c$: impossible above :data:`RHO_STEEL` $c^2$,
    unusual above :data:`RHO_LAMINATE` $c^2$.

    Args:
        max_chord: the widest ``BlChord``, m.

    Returns:
        The :class:`Bounds`, kg/m.
    """
    c2 = max_chord**2
    return Bounds(
        "kg/m", 0.0, RHO_STEEL * c2, lo_open=True, warn_hi=RHO_LAMINATE * c2,
        basis=f"above {RHO_STEEL:g} kg/m^3 x (widest BlChord {_g(max_chord)} m)^2, a solid steel section that wide",
        warn_basis=f"{RHO_LAMINATE:g} kg/m^3 x (widest BlChord {_g(max_chord)} m)^2 is a solid laminate section; "
                   "blades are hollow shells",
    )


def bending_stiffness(max_chord: float) -> Bounds:
    """``FlpStff``, ``EdgStff`` against the widest chord $c$: impossible above
    :data:`E_STEEL` $c^4/12$, unusual above :data:`E_GLASS` $c^4/12$.

    Args:
        max_chord: the widest ``BlChord``, m.

    Returns:
        The :class:`Bounds`, N m^2.
    """
    c4 = max_chord**4 / 12.0
    return Bounds(
        "N m^2", 0.0, E_STEEL * c4, lo_open=True, warn_hi=E_GLASS * c4,
        basis=f"above E = {E_STEEL:g} Pa x (widest BlChord {_g(max_chord)} m)^4 / 12, a solid steel square section",
        warn_basis=f"E = {E_GLASS:g} Pa x (widest BlChord {_g(max_chord)} m)^4 / 12 is a solid glass-laminate square "
                   "section; blades are thin-walled",
    )


def stiffness_per_mass(max_chord: float | None) -> Bounds:
    """``FlpStff`` or ``EdgStff`` per ``BMassDen``: impossible below
    :data:`EI_PER_MASS_MIN` and above :data:`SPECIFIC_MODULUS_MAX` $(c/2)^2$, unusual above
    :data:`EI_PER_MASS_UNUSUAL` $c^2$.

    Args:
        max_chord: the widest ``BlChord`` $c$, m; ``None`` gives the lower bound only.

    Returns:
        The :class:`Bounds`, m^2/s^2.
    """
    if max_chord is None:
        return Bounds("m^2/s^2", EI_PER_MASS_MIN, basis=_EI_PER_MASS_LOW)
    hi = SPECIFIC_MODULUS_MAX * (max_chord / 2.0) ** 2
    return Bounds(
        "m^2/s^2", EI_PER_MASS_MIN, hi, warn_hi=EI_PER_MASS_UNUSUAL * max_chord**2,
        basis=f"{_EI_PER_MASS_LOW}; above (E/rho of carbon fibre {SPECIFIC_MODULUS_MAX:g} m^2/s^2) x "
              f"(half the widest BlChord {_g(max_chord / 2)} m)^2 no section can be",
        warn_basis=f"{EI_PER_MASS_UNUSUAL:g} m^2/s^2 x (widest BlChord {_g(max_chord)} m)^2; real blades have ~1e6",
    )


_EI_PER_MASS_LOW = "stiffness per unit mass below 1 m^2/s^2 is no structure (mass and stiffness columns swapped?)"


def hub_mass(blades_mass: float) -> Bounds:
    """``HubMass`` against the mass of all blades: unusual above
    :data:`HUB_MASS_PER_BLADES` times it.

    Args:
        blades_mass: the mass of all blades, kg.

    Returns:
        The :class:`Bounds`, kg.
    """
    return Bounds("kg", 0.0, warn_hi=HUB_MASS_PER_BLADES * blades_mass, basis="a mass cannot be negative",
                  warn_basis=f"{HUB_MASS_PER_BLADES:g} x the blades' mass {_g(blades_mass)} kg; real hubs weigh "
                             "about as much as the blades")


def hub_inertia(blades_inertia: float) -> Bounds:
    """``HubIner`` against the blades' inertia about the shaft: unusual above it.

    Args:
        blades_inertia: the inertia of all blades about the shaft, kg m^2.

    Returns:
        The :class:`Bounds`, kg m^2.
    """
    return Bounds("kg m^2", 0.0, warn_hi=blades_inertia, basis="an inertia cannot be negative",
                  warn_basis=f"the blades' inertia about the shaft, {_g(blades_inertia)} kg m^2; real hubs have "
                             "0.1-1.2 % of it")


def generator_inertia(blades_inertia: float, gearbox_ratio: float) -> Bounds:
    """``GenIner`` (high-speed shaft) against the blades' inertia about the shaft: unusual
    where ``GBRatio``$^2$ ``GenIner`` exceeds :data:`GENERATOR_INERTIA_PER_BLADES` times it.

    Args:
        blades_inertia: the inertia of all blades about the shaft, kg m^2.
        gearbox_ratio: ``GBRatio``.

    Returns:
        The :class:`Bounds`, kg m^2.
    """
    limit = GENERATOR_INERTIA_PER_BLADES * blades_inertia / (gearbox_ratio * gearbox_ratio)  # no ** overflow
    return Bounds("kg m^2", 0.0, warn_hi=limit, basis="an inertia cannot be negative",
                  warn_basis=f"GBRatio^2 x GenIner at most {GENERATOR_INERTIA_PER_BLADES:g} x the blades' inertia "
                             f"about the shaft, {_g(blades_inertia)} kg m^2; real generators have 0.5 % to 2.3 "
                             "times it")


def drivetrain_frequency() -> Bounds:
    """The drivetrain's torsional natural frequency from ``DTTorSpr``: unusual above
    :data:`DRIVETRAIN_FREQUENCY_UNUSUAL`.

    Returns:
        The :class:`Bounds`, Hz.
    """
    return Bounds("Hz", warn_hi=DRIVETRAIN_FREQUENCY_UNUSUAL,
                  warn_basis="real drivetrains have 0.7-31 Hz; a rigid one is DrTrDOF False")


def drivetrain_damping_ratio() -> Bounds:
    """The drivetrain's torsional damping ratio from ``DTTorDmp``: unusual above 1.

    Returns:
        The :class:`Bounds`, dimensionless.
    """
    return Bounds("", warn_hi=1.0, warn_basis="critical damping; real drivetrains have 1-11 %")


def rated_generator_speed(tip_radius: float, gearbox_ratio: float) -> Bounds:
    r"""``VS_RtGnSp`` from the tip speed it gives, ``VS_RtGnSp`` / ``GBRatio`` $\times$
    ``TipRad``: impossible at :data:`TIP_SPEED_IMPOSSIBLE`, unusual above
    :data:`TIP_SPEED_UNUSUAL`.

    Args:
        tip_radius: ``TipRad``, m.
        gearbox_ratio: ``GBRatio``.

    Returns:
        The :class:`Bounds`, rpm.
    """
    per_rpm = math.pi / 30.0 / gearbox_ratio * tip_radius  # tip speed (m/s) per generator rpm
    return Bounds(
        "rpm", 0.0, TIP_SPEED_IMPOSSIBLE / per_rpm, lo_open=True, warn_hi=TIP_SPEED_UNUSUAL / per_rpm,
        basis=f"a tip speed VS_RtGnSp / GBRatio x TipRad below the speed of sound, {TIP_SPEED_IMPOSSIBLE:g} m/s",
        warn_basis=f"a tip speed of at most {TIP_SPEED_UNUSUAL:g} m/s; real rotors run at 60-100 m/s",
    )


def rated_generator_torque(tip_radius: float, air_density: float, generator_speed_rpm: float) -> Bounds:
    r"""``VS_RtTq`` from the power it gives at ``VS_RtGnSp``: unusual above the Betz limit
    of the rotor at :data:`RATED_WIND_MAX`,
    $P = \frac{16}{27} \cdot \frac{1}{2} \rho \pi R^2 V^3$.

    Args:
        tip_radius: $R$ (``TipRad``), m.
        air_density: $\rho$, kg/m^3.
        generator_speed_rpm: ``VS_RtGnSp``, rpm.

    Returns:
        The :class:`Bounds`, N m.
    """
    betz = BETZ_CP * 0.5 * air_density * math.pi * tip_radius**2 * RATED_WIND_MAX**3
    return Bounds(
        "N m", 0.0, warn_hi=betz / (generator_speed_rpm * math.pi / 30.0), basis="cannot be negative",
        warn_basis=f"a rated power VS_RtTq x VS_RtGnSp below the rotor's Betz limit at {RATED_WIND_MAX:g} m/s, "
                   f"{_g(betz / 1e6)} MW",
    )
