"""A simulation case: every setting of ``jaxrotor simulate`` in one validated record,
readable from a TOML file (``[case]`` table or top level) and overridable by CLI flags.

Each field of :class:`Case` *is* the declaration of its setting
(:func:`jaxrotor._settings.setting`): name, type, unit, valid range, default, help, and
the older flag and TOML names that still work. The ``simulate`` flags, the strict TOML
reader (:func:`read_case`), the validation messages (naming the flag, ``file:line: key`` or
Python field the value came from) and the settings table of the README are all generated
from these fields.

Units at this edge are the ones people quote: m/s, deg, rpm, s; blades and elements are
numbered from 1 (the thesis' "element 6 of blade 3"). Example::

    wind_speed = 15.0      # m/s, steady uniform (or [wind] speed = 15.0)
    pitch = 15.0           # deg
    rpm = 10.0             # initial rotor speed
    t_final = 150.0        # s
    structural_model = "reduced"   # or "fem", "elastodyn"
    inflow_model = "bemt"  # or "gdw" (generalized dynamic wake)
    [wind]
    shear_exponent = 0.2   # power law about the hub height
    [switches]
    gravity = true         # a TOML boolean: the string "false" is an error
    rotor_coupling = true
    [[faults]]
    kind = "ice"           # "ice" (factor), "stiffness" (fraction), "break" (node, time)
    blade = 3              # 1-based
    element = 6            # 1-based, from the root
    factor = 2.0
    [[faults]]
    kind = "pitch_offset"  # blade 2 at the collective pitch + 1.5 deg
    blade = 2
    offset = 1.5           # deg, |offset| <= 30
    [[faults]]
    kind = "point_mass"    # 20 kg at 30 m from the rotor apex on blade 1
    blade = 1
    radius = 30.0          # m from the rotor apex, on the blade (hub radius .. tip radius)
    mass = 20.0            # kg
"""

from __future__ import annotations

import dataclasses
import os
import tomllib
from pathlib import Path

import diffrax
import jax
import numpy as np

from .. import _validate as check
from .._settings import Setting, key_line, setting, settings_of, toml_value
from ..aero import END_NODES, GDW_SWIRLS, BEMOptions, GDWOptions, InflowAngleBracket, inflow_angle_table
from ..control import MAX_PITCH_OFFSET_DEG, DCGenerator, PitchOffset, PitchSchedule
from ..numerics import RosenbrockW
from ..structure import BrokenBlade, IceAccretion, PointMass, StiffnessLoss, StructureOptions
from ..wind import PowerLawShear, SteadyWind, TurbulenceParams, WindTimeSeries, generate_turbulence, read_bts
from ._build import STRUCTURAL_MODELS, build_system
from ._integrate import initial_state
from ._outputs import parse_noise
from ._rotor_system import INFLOW_MODELS, CouplingOptions
from ._structural_jacobian import StructuralJacobian
from ._tuning import REGION2_MODES, WIND_ESTIMATORS, discon_controller, tune_baseline_controller

SOLVERS = ("auto", "tsit5", "dopri5", "dopri8", "rosenbrock-w", "kvaerno5", "kencarp4")
"""The choices of ``Case.ode_solver``."""
POLARS = ("linear", "ccblade")
"""The choices of ``Case.polars``."""
INDUCTION_SOLVERS = ("table", "bracket")
"""The choices of ``Case.induction_solver``: :class:`jaxrotor.aero.InflowAngleTable` (built
once per process and turbine, :func:`jaxrotor.aero.inflow_angle_table`) or
:class:`jaxrotor.aero.InflowAngleBracket`."""
GENERATOR_MODELS = ("torque", "dc", "dc-output")
#: the ``controller`` choices of a :class:`Case`
CONTROLLERS = ("none", "baseline")
#: the ``region3`` choices of a :class:`Case`: the baseline controller's torque above rated
REGION3_MODES = ("torque", "power")
"""The choices of ``Case.generator``: the torque law alone, the two-way DC generator (its
current a state, its torque on the rotor), the thesis' one-way DC output model
(:class:`jaxrotor.control.DCGenerator`, sized by :meth:`~jaxrotor.control.DCGenerator.rated`)."""


@dataclasses.dataclass
class FaultSetting:
    """One blade fault as a user writes it (1-based numbers).

    Converted to the model's fault (0-based, :class:`jaxrotor.structure.IceAccretion`,
    :class:`jaxrotor.structure.StiffnessLoss`, :class:`jaxrotor.control.PitchOffset`,
    :class:`jaxrotor.structure.PointMass` or :class:`jaxrotor.structure.BrokenBlade`) by
    :func:`model_faults`.

    Attributes:
        kind: ``"ice"`` (mass density times ``factor``, thesis 4.5.2), ``"stiffness"``
            (bending stiffness times ``1 - fraction`` in flap and edge),
            ``"pitch_offset"`` (the blade at the collective pitch + ``offset``),
            ``"point_mass"`` (``mass`` at ``radius``) or ``"break"`` (the blade beyond
            ``node`` lost at ``time``, thesis 6.4).
        blade: blade number, 1-based.
        element: element number, 1-based from the root (ice, stiffness).
        factor: ice mass factor, in [0, 100].
        fraction: stiffness lost, in [0, 0.999999].
        offset: pitch offset, deg, in [-30, 30] (:data:`jaxrotor.control.MAX_PITCH_OFFSET_DEG`).
        radius: point mass radius, m from the rotor apex (checked against the blade by
            :func:`model_faults`).
        mass: point mass, kg, >= 0.
        node: break node, from the root node 0: the blade keeps elements 1..node.
        time: break time, s.
        source: where it was given (``--ice 3:6:2``, ``case.toml:12: [[faults]] 1``).
    """

    kind: str = setting(str, "fault kind", default="ice",
                        choices=("ice", "stiffness", "pitch_offset", "point_mass", "break"))
    blade: int = setting(int, "blade number, 1-based", default=1, minimum=1)
    element: int = setting(int, "element number, 1-based from the root", default=1, minimum=1)
    factor: float = setting(float, "ice: the element's mass density is multiplied by this", default=2.0,
                            minimum=0.0, maximum=100.0)
    fraction: float = setting(float, "stiffness: the fraction of the bending stiffness lost", default=0.5,
                              minimum=0.0, maximum=0.999999)
    offset: float = setting(float, "pitch offset: the blade's pitch minus the collective pitch", "deg", 0.0,
                            minimum=-MAX_PITCH_OFFSET_DEG, maximum=MAX_PITCH_OFFSET_DEG)
    radius: float = setting(float, "point mass: its distance from the rotor apex", "m", 0.0, minimum=0.0)
    mass: float = setting(float, "point mass: its mass", "kg", 0.0, minimum=0.0)
    node: int = setting(int, "break: the node where the blade breaks (root node 0; it keeps elements 1..node)",
                        default=1, minimum=1)
    time: float = setting(float, "break: when the blade breaks", unit="s", default=0.0, minimum=0.0)
    source: str = dataclasses.field(default="Case.faults", compare=False)

    #: the keys each kind takes (besides ``kind``), in the order of the CLI form
    KEYS = {"ice": ("blade", "element", "factor"), "stiffness": ("blade", "element", "fraction"),
            "pitch_offset": ("blade", "offset"), "point_mass": ("blade", "radius", "mass"),
            "break": ("blade", "node", "time")}
    #: the keys a TOML fault table must give
    REQUIRED = {"ice": ("blade", "element"), "stiffness": ("blade", "element"), "pitch_offset": ("blade", "offset"),
                "point_mass": ("blade", "radius", "mass"), "break": ("blade", "node", "time")}

    def validate(self) -> FaultSetting:
        """Check every field.

        Returns:
            ``self``, its fields in their canonical types.

        Raises:
            InputError: a field out of range (the message names the source and the key).
        """
        for s in settings_of(FaultSetting):
            setattr(self, s.name, s.check(getattr(self, s.name), f"{self.source}: {s.name}"))
        return self


#: kind -> (CLI flag, its metavar, the magnitude's key, help); the metavar's fields are ``FaultSetting.KEYS[kind]``
FAULT_FLAGS = {
    "ice": ("--ice", "BLADE:ELEMENT:FACTOR", "factor",
            "ice on one element (1-based blade, element from the root): its mass density times FACTOR"),
    "stiffness": ("--stiffness-loss", "BLADE:ELEMENT:FRACTION", "fraction",
                  "a stiffness loss on one element (1-based): its bending stiffness times 1 - FRACTION"),
    "pitch_offset": ("--pitch-offset", "BLADE:DEG", "offset",
                     "a pitch misalignment (aerodynamic imbalance): the blade (1-based) at the collective pitch + DEG, "
                     f"DEG in [-{MAX_PITCH_OFFSET_DEG:g}, {MAX_PITCH_OFFSET_DEG:g}]"),
    "point_mass": ("--point-mass", "BLADE:RADIUS_M:KG", "mass",
                   "a mass imbalance: KG kg concentrated on the blade (1-based) at RADIUS_M m from the rotor apex"),
    "break": ("--break", "BLADE:NODE:TIME", "time",
              "the blade (1-based) breaks at NODE (root = node 0: it keeps elements 1..NODE) at TIME s; one per run"),
}

def _form(keys, declared) -> str:
    """What a CLI form holds, in words, from its keys' declared types ("two integers and a number")."""
    words = {1: "an integer", 2: "two integers"}, {1: "a number", 2: "two numbers"}
    counts = [sum(declared[k].type is t for k in keys) for t in (int, float)]
    return " and ".join(w[n] for w, n in zip(words, counts) if n)


def fault_from_text(kind: str, text: str, flag: str) -> FaultSetting:
    """A fault from its CLI form (``BLADE:ELEMENT:MAGNITUDE``, ``BLADE:DEG``,
    ``BLADE:RADIUS_M:KG``, ``BLADE:NODE:TIME``; 1-based numbers).

    Args:
        kind: a key of :data:`FAULT_FLAGS`.
        text: the flag's value, e.g. ``"3:6:2"``.
        flag: the flag typed, for messages.

    Returns:
        The checked :class:`FaultSetting`.

    Raises:
        InputError: the text is not of the flag's form, or a value is out of range.
    """
    parts = text.split(":")
    _, metavar, _, _ = FAULT_FLAGS[kind]
    keys = FaultSetting.KEYS[kind]
    declared = {s.name: s for s in settings_of(FaultSetting)}
    source = f"{flag} {text}"
    try:
        if len(parts) != len(keys):
            raise ValueError
        values = {k: declared[k].type(v) for k, v in zip(keys, parts)}
    except ValueError:
        raise check.InputError(f"{source}: must be {metavar} ({_form(keys, declared)}, 1-based), got {text!r}") from None
    return FaultSetting(kind, source=source, **values).validate()


#: the settings that apply to ``inflow_model = "gdw"`` only (an error under the BEMT if given;
#: a record's attributes of them are not the user's choice under the BEMT)
GDW_SETTINGS = ("gdw_swirl", "gdw_min_wind")


@dataclasses.dataclass
class Case:
    """Settings of one simulation (module docstring).

    Every field but ``faults`` and ``sources`` is a setting declared with
    :func:`jaxrotor._settings.setting`: its unit, valid values, default and meaning are
    in the settings table (``jaxrotor simulate --help``, :func:`case_settings`).

    Attributes:
        faults: the blade faults, a tuple of :class:`FaultSetting` (or of mappings, checked
            by :meth:`validate`).
        sources: where each value came from, setting name -> the flag, ``file:line: key``
            or Python field; validation messages name it.
    """

    wind_speed: float = setting(float, "steady wind speed at hub height (the mean of a turbulent field)", "m/s",
                                15.0, minimum=0.0, maximum=100.0, flag_aliases=("--wind",),
                                key_aliases=("wind", "wind.speed"))
    pitch: float = setting(float, "collective blade pitch, positive to feather (90 = feathered)", "deg", 15.0,
                           minimum=-90.0, maximum=90.0)
    rpm: float = setting(float, "initial rotor speed (negative: turning backwards)", "rpm", 10.0,
                         minimum=-1000.0, maximum=1000.0)
    t_final: float = setting(float, "simulated time", "s", 150.0, minimum=0.0, exclusive_minimum=True,
                             maximum=1e6, flag_aliases=("--tmax",), key_aliases=("tmax",))
    dt_save: float = setting(float, "output interval", "s", 0.05, minimum=0.0, exclusive_minimum=True)
    structural_model: str = setting(str, "blade model: FEM modes (reduced), full FEM (fem) or ElastoDyn's "
                                         "polynomial modes (elastodyn)", default="reduced", choices=STRUCTURAL_MODELS,
                                    flag_aliases=("--model",), key_aliases=("model",))
    n_elements: int = setting(int, "finite elements per blade", "", 15, minimum=2, maximum=200,
                              flag_aliases=("--elements",))
    n_flap: int = setting(int, "flap modes per blade of the reduced model", "", 2, minimum=0, maximum=20)
    n_edge: int = setting(int, "edge modes per blade of the reduced model", "", 1, minimum=0, maximum=20)
    ode_solver: str = setting(str, "ODE solver (auto: Tsit5 for modal models, Rosenbrock-W ROS34PW2 for the FEM)",
                              default="auto", choices=SOLVERS, flag_aliases=("--solver",), key_aliases=("solver",))
    rtol: float = setting(float, "relative tolerance of the step control", "", 1e-3, minimum=0.0,
                          exclusive_minimum=True, maximum=1.0)
    atol: float = setting(float, "absolute tolerance of the step control", "", 1e-4, minimum=0.0,
                          exclusive_minimum=True, maximum=1.0)
    max_steps: int = setting(int, "solver step limit", "", 400_000, minimum=1, maximum=100_000_000)
    shear_exponent: float = setting(float, "power-law wind shear exponent about the hub height", "", 0.0,
                                    minimum=0.0, maximum=1.0, flag_aliases=("--shear",), table="wind")
    wind_step: tuple | None = setting(tuple, "wind step: time, speed before, speed after", "s, m/s, m/s",
                                      length=3, metavar="T:BEFORE:AFTER", key_aliases=("wind.step",))
    wind_ramp: tuple | None = setting(tuple, "wind ramp: start, end, speed before, speed after",
                                      "s, s, m/s, m/s", length=4, metavar="T0:T1:BEFORE:AFTER",
                                      key_aliases=("wind.ramp",))
    pitch_step: tuple | None = setting(tuple, "pitch step: time, pitch before, pitch after", "s, deg, deg",
                                       length=3, metavar="T:BEFORE:AFTER")
    bts: str | None = setting(str, "TurbSim full-field .bts file (relative to the TOML file)", metavar="FILE",
                              table="wind", existing_file=True)
    turbulence_seed: int | None = setting(int, "seed of the built-in Kaimal/IEC turbulence generator", "",
                                          minimum=0, maximum=2**31 - 1, table="wind")
    turbulence_intensity: float | None = setting(float, "turbulence intensity of the built-in generator (default: "
                                                        "IEC class A)", "", minimum=0.0, exclusive_minimum=True,
                                                 maximum=1.0, flag_aliases=("--ti",), table="wind")
    gravity: bool = setting(bool, "gravity on the blades", default=True, table="switches")
    centrifugal_stiffening: bool = setting(bool, "centrifugal stiffening of the blades", default=True,
                                           flag_aliases=("--no-centrifugal",), table="switches")
    rotor_coupling: bool = setting(bool, "rotor-elastic coupling terms (thesis Eqs. 3.12-3.13)", default=True,
                                   flag_aliases=("--no-coupling",), table="switches")
    fsi: bool = setting(bool, "blade elastic velocities in the inflow (thesis Eq. 2.26)", default=True,
                        table="switches")
    inflow_model: str = setting(str, "inflow: steady BEMT or the generalized dynamic wake", default="bemt",
                                choices=INFLOW_MODELS, flag_aliases=("--inflow",), key_aliases=("inflow",))
    gdw_swirl: str = setting(str, "the GDW's tangential induction: from a BEMT solve of the same sections (bem, the "
                                  "thesis) or from momentum theory (momentum, AeroDyn 14: no root find, the BEMT "
                                  "only for a run whose mean wind is below 8 m/s; the load cases' GDW) "
                                  "or none", default="bem", choices=GDW_SWIRLS)
    gdw_min_wind: float = setting(float, "the GDW's fallback: the BEMT for a run whose mean hub-height wind is below "
                                         "this (AeroDyn 14's rule, 8; the load cases use the rated wind speed)", "m/s",
                                  8.0, minimum=0.0)
    induction_solver: str = setting(str, "the BEMT's induction solve at every evaluation: Newton's method from a "
                                         "tabulated root (table: the bracket's root within 1e-10 rad, half the "
                                         "time of a run) or the bracketed root find itself (bracket)",
                                    default="table", choices=INDUCTION_SOLVERS)
    end_nodes: str = setting(str, "blade nodes on the hub/tip radius: moved 1 % inward (ccblade) or with "
                                  "AeroDyn's fixed induction a = 1 (aerodyn)", default="ccblade", choices=END_NODES)
    drag_in_induction: bool = setting(bool, "drag in the induction (CCBlade usecd, AeroDyn AIDrag/TIDrag)",
                                      default=True, table="switches")
    fst: str | None = setting(str, "OpenFAST .fst deck instead of the bundled WindPACT 1.5 MW (relative to the "
                                   "TOML file)", metavar="FILE", existing_file=True)
    polars: str = setting(str, "polar interpolation: linear (AeroDyn) or CCBlade's smoothing splines",
                          default="linear", choices=POLARS)
    generator: str = setting(str, "generator: the torque law alone (torque), a DC generator whose current loop "
                                  "follows the torque law and whose torque acts on the rotor (dc), or the "
                                  "thesis' one-way DC model, voltage and current as outputs only (dc-output)",
                             default="torque", choices=GENERATOR_MODELS)
    controller: str = setting(str, "closed-loop control: none (the fixed pitch and the deck's torque law) or "
                                   "baseline (ROSCO-like variable-speed torque and gain-scheduled PI pitch, tuned "
                                   "from the rotor's Cp surface; --pitch is then the initial pitch, by default the "
                                   "steady pitch of the wind)", default="none", choices=CONTROLLERS)
    region3: str = setting(str, "baseline controller above rated: constant generator torque (torque) or constant "
                                "power on the filtered speed (power, ROSCO's VS_ConstPower 1; a --discon file's "
                                "VS_ConstPower decides for it)", default="torque", choices=REGION3_MODES)
    region2: str = setting(str, "baseline controller below rated: the torque law k w^2 with its region 2 1/2 (kw2), "
                                "or ROSCO's tip-speed-ratio tracking PI with the speed reference from the estimated "
                                "wind (tsr-wind, VS_ControlMode 2), the power (tsr-power, 3) or the torque "
                                "(tsr-torque, 4); a --discon file's VS_ControlMode decides for it", default="kw2",
                           choices=REGION2_MODES)
    peak_shaving: float | None = setting(float, "baseline controller's peak shaving: a minimum pitch over the "
                                                "estimated wind that caps the steady thrust at this fraction of its "
                                                "unshaved peak (ROSCO's PS_Mode 1 and ps_percent, 0.8 in its "
                                                "examples; a --discon file's PS_Mode decides for it)", "", None,
                                         minimum=0.0, exclusive_minimum=True, maximum=1.0, metavar="FRACTION")
    wind_estimator: str = setting(str, "baseline controller's wind estimate for --region2 tsr-wind and peak shaving: "
                                       "the hub wind low-passed (hub, ROSCO's WE_Mode 0) or immersion and invariance "
                                       "on the rotor's torque balance (immersion-invariance, WE_Mode 1) or ROSCO's "
                                       "extended Kalman filter (kalman, WE_Mode 2)",
                                  default="hub", choices=WIND_ESTIMATORS)
    discon: str | None = setting(str, "ROSCO DISCON.IN whose gains, filter and limits the baseline controller "
                                      "takes instead of tuning (relative to the TOML file; needs --controller "
                                      "baseline)", metavar="FILE", existing_file=True)
    output: str = setting(str, "output path stem (.nc and .png are added)", default="out/simulate", metavar="STEM",
                          flag_aliases=("--out",))
    noise: str | None = setting(str, "seeded Gaussian sensor noise on written channels: CHANNEL=STD,... in the "
                                     "channels' units, or 'default' (encoder, strain-derived deflection, power "
                                     "transducer: jaxrotor.system.SENSOR_NOISE)", metavar="CHANNEL=STD,...")
    noise_seed: int = setting(int, "seed of the sensor noise", default=0, minimum=0)
    faults: tuple = ()
    sources: dict = dataclasses.field(default_factory=dict, repr=False, compare=False)

    def source(self, name: str) -> str:
        """Where the value of a field came from.

        Args:
            name: the field.

        Returns:
            The flag, file and key; for a field left at its default, its CLI flag when the
            case came from the command line (some field has a flag as its source), else
            ``Case.<name>``.
        """
        if name in self.sources:
            return self.sources[name]
        if any(str(v).startswith("--") for v in self.sources.values()):
            flag = next((s.cli_flag for s in case_settings() if s.name == name), "")
            if flag:
                return flag
        return f"Case.{name}"

    def validate(self) -> Case:
        """Check every setting and their combination.

        A setting that would be silently ignored is an error.

        Returns:
            ``self``, its fields in their canonical types.

        Raises:
            InputError: a setting out of range, two wind inputs, a setting that is not
                used, or an inconsistent combination (the message names what the user
                typed).
        """
        for s in settings_of(Case):
            setattr(self, s.name, s.check(getattr(self, s.name), self.source(s.name)))
        self.faults = tuple(f if isinstance(f, FaultSetting) else _fault_from_mapping(f, "Case.faults").validate()
                            for f in self.faults)
        given = [n for n in ("wind_step", "wind_ramp", "bts", "turbulence_seed") if getattr(self, n) is not None]
        if len(given) > 1:
            raise check.InputError(f"{self.source(given[0])} and {self.source(given[1])}: give at most one wind "
                                   "input (a step, a ramp, a .bts file or a turbulence seed)")
        self._unused("turbulence_intensity", self.turbulence_seed is None, "applies to --turbulence-seed only")
        self._unused("wind_speed", bool({"wind_step", "wind_ramp", "bts"} & set(given)),
                     f"is not used with {self.source(given[0]) if given else ''} (it sets its own wind)")
        self._unused("shear_exponent", self.bts is not None, "is not used with a .bts file (its field has its shear)")
        self._unused("pitch", self.pitch_step is not None, f"is not used with {self.source('pitch_step')}")
        self._unused("discon", self.controller != "baseline", f"needs the baseline controller "
                                                              f"({self.source('controller')} baseline), got "
                                                              f"{self.controller!r}")
        # (the default, constant torque, is the torque law's own region 3: harmless anywhere, and
        # what a record's attributes carry)
        power = self.region3 != "torque"
        self._unused("region3", power and self.controller != "baseline",
                     f"needs the baseline controller ({self.source('controller')} baseline), got {self.controller!r}")
        self._unused("region3", power and self.discon is not None,
                     f"is not used with {self.source('discon')} (the file's VS_ConstPower sets region 3)")
        for name, given, field in (("region2", self.region2 != "kw2", "VS_ControlMode"),
                                   ("peak_shaving", self.peak_shaving is not None, "PS_Mode"),
                                   ("wind_estimator", self.wind_estimator != "hub", "WE_Mode")):
            self._unused(name, given and self.controller != "baseline", f"needs the baseline controller "
                                                                         f"({self.source('controller')} baseline), got "
                                                                         f"{self.controller!r}")
            self._unused(name, given and self.discon is not None,
                         f"is not used with {self.source('discon')} (the file's {field} decides)")
        self._unused("wind_estimator", self.wind_estimator != "hub" and self.region2 != "tsr-wind"
                     and self.peak_shaving is None,
                     f"is used by {self.source('region2')} tsr-wind and {self.source('peak_shaving')} only "
                     f"(got {self.source('region2')} {self.region2} without peak shaving)")
        if self.controller != "none" and self.pitch_step is not None:
            raise check.InputError(f"{self.source('pitch_step')}: a prescribed pitch step is not used with "
                                   f"{self.source('controller')} = {self.controller!r} (the controller sets the pitch)")
        for name in ("n_flap", "n_edge"):
            self._unused(name, self.structural_model != "reduced",
                         f"applies to the reduced model only (structural_model is {self.structural_model!r})")
        if self.structural_model == "reduced" and self.n_flap + self.n_edge < 1:
            raise check.InputError(f"{self.source('n_flap')}, {self.source('n_edge')}: keep at least one mode "
                                   f"(n_flap + n_edge >= 1), got {self.n_flap} + {self.n_edge}")
        for name in GDW_SETTINGS:
            self._unused(name, self.inflow_model != "gdw",
                         f"applies to {self.source('inflow_model')} gdw only (got {self.inflow_model!r})")
            value = getattr(self, name)
            if value != Case.__dataclass_fields__[name].default and self.inflow_model != "gdw":  # (a Python caller's)
                raise check.InputError(f"{self.source(name)} = {value!r} applies to "
                                       f"{self.source('inflow_model')} 'gdw' only, got {self.inflow_model!r}")
        if self.inflow_model == "gdw" and self.end_nodes != "ccblade":
            raise check.InputError(f"{self.source('end_nodes')}: the GDW inflow supports 'ccblade' only, got "
                                   f"{self.end_nodes!r}")
        if self.dt_save > self.t_final:
            raise check.InputError(f"{self.source('dt_save')}: must be <= t_final = {self.t_final:g} s, got "
                                   f"{self.dt_save:g} s")
        if self.noise is not None:
            parse_noise(self.noise, self.source("noise"))  # the entries' form; the channels when written
        self._unused("noise_seed", self.noise is None, f"is not used without {self.source('noise')}")
        return self

    def _unused(self, name: str, unused: bool, why: str) -> None:
        if unused and name in self.sources:
            raise check.InputError(f"{self.source(name)} {why}")


def case_settings() -> tuple[Setting, ...]:
    """The declarations of every :class:`Case` setting.

    Returns:
        One ``Setting`` per field, in field order.
    """
    return settings_of(Case)


def _fault_from_mapping(raw, source: str) -> FaultSetting:
    if not isinstance(raw, dict):
        raise check.InputError(f"{source}: a fault must be a table, got {raw!r}")
    kind = raw.get("kind")
    check.one_of(f"{source}: kind", kind, tuple(FaultSetting.KEYS))
    allowed = FaultSetting.KEYS[kind]
    for key in raw:
        if key != "kind" and key not in allowed:
            raise check.InputError(f"{source}: unknown key {key!r} for kind = {kind!r} (known: {', '.join(allowed)})")
    for key in FaultSetting.REQUIRED[kind]:
        if key not in raw:
            raise check.InputError(f"{source}: missing key {key!r}")
    return FaultSetting(kind=kind, source=source, **{k: raw[k] for k in allowed if k in raw})


def read_case(path: str | os.PathLike) -> Case:
    """Read a TOML case file strictly.

    Every key must be a declared setting (or one of its older names), of the right TOML
    type, at the top level or in a ``[case]`` table; paths (``bts``, ``fst``, ``discon``) are relative
    to the file.

    Args:
        path: the TOML file.

    Returns:
        The validated :class:`Case`.

    Raises:
        InputError: a missing or invalid file, an unknown key, a wrong type, a value out
            of range or a key given twice; the message names the file, the line and the
            key.
    """
    path = Path(path)
    try:
        text = path.read_text()
        raw = tomllib.loads(text)
    except FileNotFoundError:
        raise check.InputError(f"{path}: file not found") from None
    except tomllib.TOMLDecodeError as err:
        raise check.InputError(f"{path}: not valid TOML ({err})") from None
    top = raw.get("case", raw) if isinstance(raw.get("case"), dict) else raw
    settings = case_settings()
    lookup: dict[tuple[str | None, str], Setting] = {}
    for s in settings:
        lookup[(None, s.toml_key)] = s
        if s.table:
            lookup[(s.table, s.toml_key)] = s
        for alias in s.key_aliases:
            table, _, key = alias.rpartition(".")
            lookup[(table or None, key)] = s
    values, sources, faults = {}, {}, []

    def where(key, table=None):
        line = key_line(text, key, table)
        label = f"[{table}] {key}" if table else key
        return f"{path}:{line}: {label}" if line else f"{path}: {label}"

    def put(s: Setting, value, source: str):
        if s.name in values:
            raise check.InputError(f"{source}: {s.name} is given twice (also at {sources[s.name]})")
        if s.name in ("bts", "fst", "discon") and isinstance(value, str):
            value = str((path.parent / value).resolve())
        values[s.name] = toml_value(s, value, source)
        sources[s.name] = source

    for key, value in top.items():
        if key == "faults":
            if not isinstance(value, list):
                raise check.InputError(f"{where(key)}: must be an array of tables ([[faults]])")
            headers = [n for n, line in enumerate(text.splitlines(), start=1) if line.strip().startswith("[[faults]]")]
            for i, f in enumerate(value, start=1):
                line = f":{headers[i - 1]}" if len(headers) == len(value) else ""
                faults.append(_fault_from_mapping(f, f"{path}{line}: [[faults]] number {i}").validate())
        elif isinstance(value, dict):
            for k, v in value.items():
                s = lookup.get((key, k))
                if s is None:
                    known = sorted(kk for (t, kk) in lookup if t == key)
                    raise check.InputError(f"{where(k, key)}: unknown key" + (f" (known in [{key}]: {', '.join(known)})"
                                                                           if known else f" (no table [{key}])"))
                put(s, v, where(k, key))
        else:
            s = lookup.get((None, key))
            if s is None:
                raise check.InputError(f"{where(key)}: unknown key (see `jaxrotor simulate --help` or the README's "
                                       "settings table)")
            put(s, value, where(key))
    return Case(**values, faults=tuple(faults), sources=sources).validate()


def _solver(name: str):
    if name == "auto":
        return None
    if name == "rosenbrock-w":
        return RosenbrockW(jacobian=StructuralJacobian())
    return {"tsit5": diffrax.Tsit5, "dopri5": diffrax.Dopri5, "dopri8": diffrax.Dopri8,
            "kvaerno5": diffrax.Kvaerno5, "kencarp4": diffrax.KenCarp4}[name]()


def model_faults(case: Case, turbine) -> tuple:
    """The case's faults as model faults (0-based).

    Args:
        case: the case.
        turbine: the turbine it runs on.

    Returns:
        A tuple of :class:`jaxrotor.structure.IceAccretion`,
        :class:`jaxrotor.structure.StiffnessLoss`, :class:`jaxrotor.control.PitchOffset`
        (rad), :class:`jaxrotor.structure.PointMass` and
        :class:`jaxrotor.structure.BrokenBlade`.

    Raises:
        InputError: a blade or element that does not exist on this turbine and mesh, or a
            point mass off the blade (messages in the user's 1-based numbers and units).
    """
    out = []
    nb = turbine.rotor.n_blades
    for f in case.faults:
        if f.blade > nb:
            raise check.InputError(f"{f.source}: blade {f.blade} does not exist (blades 1..{nb})")
        if f.kind == "break":
            if f.node >= case.n_elements:
                raise check.InputError(f"{f.source}: node {f.node} is not inside the blade (break nodes 1.."
                                       f"{case.n_elements - 1}; node {case.n_elements} is the tip, "
                                       f"{case.source('n_elements')} = {case.n_elements})")
            if f.time >= case.t_final:
                raise check.InputError(f"{f.source}: the break time {f.time:g} s is not before the end of the run "
                                       f"({case.source('t_final')} = {case.t_final:g} s)")
            out.append(BrokenBlade(f.blade - 1, f.node, f.time))
            continue
        if f.kind == "pitch_offset":
            out.append(PitchOffset(f.blade - 1, np.radians(f.offset)))
            continue
        if f.kind == "point_mass":
            hub, tip = float(turbine.rotor.hub_radius), float(turbine.rotor.tip_radius)
            if not hub <= f.radius <= tip:
                raise check.InputError(f"{f.source}: radius {f.radius:g} m is not on the blade ({hub:g}..{tip:g} m "
                                       "from the rotor apex)")
            out.append(PointMass(f.blade - 1, f.radius, f.mass))
            continue
        if f.element > case.n_elements:
            raise check.InputError(f"{f.source}: element {f.element} does not exist (elements 1..{case.n_elements} "
                                   f"from the root; {case.source('n_elements')} = {case.n_elements})")
        if f.kind == "ice":
            out.append(IceAccretion(f.blade - 1, (f.element - 1,), mass_factor=f.factor))
        else:
            out.append(StiffnessLoss(f.blade - 1, (f.element - 1,), flap_fraction=f.fraction, edge_fraction=f.fraction))
    return tuple(out)


def system_from_case(case: Case, turbine):
    """The system, initial state and ODE solver of a case.

    Args:
        case: the case (validated here).
        turbine: the turbine it runs on.

    Returns:
        ``(system, y0, solver)``: the :class:`jaxrotor.system.RotorSystem`, its initial
        :class:`jaxrotor.system.SystemState` and the ``diffrax`` solver (None for
        ``"auto"``: :func:`jaxrotor.system.default_solver` decides).

    Raises:
        InputError: the case is invalid or does not fit the turbine.
    """
    case.validate()
    hub = float(turbine.rotor.hub_height)
    if case.wind_step is not None:
        t, a, b = case.wind_step
        wind = WindTimeSeries.step(t, a, b, rise_time=0.5)
    elif case.wind_ramp is not None:
        wind = WindTimeSeries.ramp(*case.wind_ramp)
    elif case.bts is not None:
        wind = read_bts(case.bts)
    elif case.turbulence_seed is not None:
        params = TurbulenceParams(case.wind_speed, hub_height=hub, shear_exponent=case.shear_exponent,
                                  turbulence_intensity=case.turbulence_intensity, duration=case.t_final + 10.0)
        wind = generate_turbulence(params, jax.random.key(int(case.turbulence_seed)))
    else:
        wind = SteadyWind(case.wind_speed)
    if case.shear_exponent > 0 and case.turbulence_seed is None and case.bts is None:
        wind = PowerLawShear(wind, hub_height=hub, exponent=case.shear_exponent)
    if case.pitch_step is not None:
        t, a, b = case.pitch_step
        pitch = PitchSchedule.step(t, np.radians(a), np.radians(b))
    else:
        pitch = PitchSchedule.constant(np.radians(case.pitch))
    if case.generator != "torque" and turbine.controller is None:
        raise check.InputError(f"{case.source('generator')} = {case.generator!r}: the turbine {turbine.name!r} has no "
                               "torque controller to size the DC generator on")
    bem_options = BEMOptions(end_nodes=case.end_nodes, drag_in_induction=case.drag_in_induction)
    bem_solver = (inflow_angle_table(turbine, bem_options) if case.induction_solver == "table"
                  else InflowAngleBracket())
    options = StructureOptions(gravity=case.gravity, centrifugal_stiffening=case.centrifugal_stiffening,
                               rotor_coupling=case.rotor_coupling)
    system = build_system(
        turbine, wind=wind, pitch=pitch, structural_model=case.structural_model, n_elements=case.n_elements,
        n_flap=case.n_flap, n_edge=case.n_edge, structure_options=options,
        coupling=CouplingOptions(fsi=case.fsi), faults=model_faults(case, turbine), inflow_model=case.inflow_model,
        gdw_options=GDWOptions(swirl=case.gdw_swirl, min_wind_speed=case.gdw_min_wind),
        bem_options=bem_options, bem_solver=bem_solver,
        dc_generator=(None if case.generator == "torque" else
                      DCGenerator.rated(turbine.controller, coupled=case.generator == "dc")),
    )
    if case.controller == "baseline":
        controller, schedule = tune_baseline_controller(  # the schedule: the starting pitch, cut-out
            system, constant_power=case.region3 == "power", region2=case.region2, peak_shaving=case.peak_shaving,
            wind_estimator=case.wind_estimator)
        if case.discon is not None:
            controller = discon_controller(case.discon, controller, case.source("discon"))
        cut_out = float(schedule.wind_speed[-1])
        if case.wind_speed > cut_out + 1e-9:
            import warnings

            from ..errors import PlausibilityWarning

            warnings.warn(f"{case.source('wind_speed')} = {case.wind_speed:g} m/s is above the cut-out {cut_out:g} m/s "
                          f"of the {case.source('controller')} baseline schedule: a turbine would be parked; the run "
                          f"starts from the schedule's pitch at {cut_out:g} m/s", PlausibilityWarning, stacklevel=2)
        start = np.radians(case.pitch) if "pitch" in case.sources else schedule.pitch_at(case.wind_speed)
        pitch = PitchSchedule.constant(start).with_blade_offset(system.pitch.blade_offset)
        system = dataclasses.replace(system, pitch=pitch, controller=controller)
    y0 = initial_state(system, case.rpm * np.pi / 30.0)
    return system, y0, _solver(case.ode_solver)
