"""A simulation case: every setting of ``jaxrotor simulate`` in one validated record,
readable from a TOML file (``[case]`` table or top level) and overridable by CLI flags.

Units at this edge are the ones people quote: m/s, deg, rpm, s. Example::

    wind = 15.0            # m/s, steady uniform (or use the [wind] table)
    pitch = 15.0           # deg
    rpm = 10.0             # initial rotor speed
    t_final = 150.0
    structural_model = "reduced"   # or "fem", "elastodyn"
    inflow = "bemt"        # or "gdw" (generalized dynamic wake)
    [wind]
    shear_exponent = 0.2   # power law about the hub height
    step = [40.0, 10.0, 15.0]      # t, before, after (m/s)
    bts = "turb.bts"       # TurbSim full field (relative to the TOML file)
    turbulence_seed = 3    # built-in Kaimal/IEC generator
    turbulence_intensity = 0.15
    [switches]
    gravity = true
    centrifugal_stiffening = true
    rotor_coupling = true
    fsi = true
    [[faults]]
    kind = "ice"           # or "stiffness"
    blade = 3              # 1-based, as the thesis
    element = 6
    factor = 2.0
"""

from __future__ import annotations

import dataclasses
import math
import os
import tomllib
from pathlib import Path

from .. import _validate as check

SOLVERS = ("auto", "tsit5", "dopri5", "dopri8", "rosenbrock-w", "kvaerno5", "kencarp4")


@dataclasses.dataclass
class Case:
    """Settings of one simulation (see module docstring)."""

    wind: float = 15.0
    pitch: float = 15.0
    rpm: float = 10.0
    t_final: float = 150.0
    dt_save: float = 0.05
    structural_model: str = "reduced"
    n_elements: int = 15
    n_flap: int = 2
    n_edge: int = 1
    solver: str = "auto"
    rtol: float = 1e-3
    atol: float = 1e-4
    max_steps: int = 400_000
    shear_exponent: float = 0.0
    wind_step: tuple | None = None  # (t, before, after)
    wind_ramp: tuple | None = None  # (t0, t1, before, after)
    pitch_step: tuple | None = None  # (t, before deg, after deg)
    bts: str | None = None
    turbulence_seed: int | None = None
    turbulence_intensity: float | None = None
    gravity: bool = True
    centrifugal_stiffening: bool = True
    rotor_coupling: bool = True
    fsi: bool = True
    inflow: str = "bemt"
    end_nodes: str = "ccblade"  # BEMOptions.end_nodes: "aerodyn" for comparisons with OpenFAST
    drag_in_induction: bool = True
    faults: tuple = ()
    output: str = "out/simulate"

    def validate(self) -> Case:
        """Check every setting (``InputError`` naming the field and value); returns self."""
        def finite(name, lo=None, strict=True):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not math.isfinite(v):
                raise check.InputError(f"Case.{name}: must be a finite number, got {v!r}")
            if lo is not None and (v <= lo if strict else v < lo):
                raise check.InputError(f"Case.{name}: must be {'>' if strict else '>='} {lo}, got {v!r}")

        finite("wind", 0.0, strict=False)
        finite("pitch")
        finite("rpm", 0.0, strict=False)
        finite("t_final", 0.0)
        finite("dt_save", 0.0)
        finite("rtol", 0.0)
        finite("atol", 0.0)
        finite("shear_exponent", 0.0, strict=False)
        if self.shear_exponent > 1.0:
            raise check.InputError(f"Case.shear_exponent: must be in [0, 1], got {self.shear_exponent!r}")
        from .build import STRUCTURAL_MODELS

        if self.structural_model not in STRUCTURAL_MODELS:
            raise check.InputError(f"Case.structural_model: one of {STRUCTURAL_MODELS}, got {self.structural_model!r}")
        if self.inflow not in ("bemt", "gdw"):
            raise check.InputError(f"Case.inflow: 'bemt' or 'gdw', got {self.inflow!r}")
        from ..aero.bem import END_NODES

        if self.end_nodes not in END_NODES:
            raise check.InputError(f"Case.end_nodes: one of {END_NODES}, got {self.end_nodes!r}")
        if self.solver not in SOLVERS:
            raise check.InputError(f"Case.solver: one of {SOLVERS}, got {self.solver!r}")
        for name, n in (("wind_step", 3), ("wind_ramp", 4), ("pitch_step", 3)):
            v = getattr(self, name)
            if v is not None and (len(v) != n or not all(isinstance(x, (int, float)) and math.isfinite(x) for x in v)):
                raise check.InputError(f"Case.{name}: must be {n} finite numbers, got {v!r}")
        if sum(x is not None for x in (self.wind_step, self.wind_ramp, self.bts, self.turbulence_seed)) > 1:
            raise check.InputError("Case: give at most one of wind step, wind ramp, bts file, turbulence seed")
        for f in self.faults:
            if f.get("kind") not in ("ice", "stiffness"):
                raise check.InputError(f"Case.faults: kind must be 'ice' or 'stiffness', got {f.get('kind')!r}")
        return self


_WIND_KEYS = {"speed": "wind", "shear_exponent": "shear_exponent", "step": "wind_step", "ramp": "wind_ramp",
              "bts": "bts", "turbulence_seed": "turbulence_seed", "turbulence_intensity": "turbulence_intensity"}


def read_case(path: str | os.PathLike) -> Case:
    """Read a TOML case file; unknown keys are an error naming the key and the file."""
    path = Path(path)
    try:
        raw = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise check.InputError(f"{path}: file not found") from None
    except tomllib.TOMLDecodeError as err:
        raise check.InputError(f"{path}: not valid TOML ({err})") from None
    raw = dict(raw.get("case", raw))
    kw: dict = {}
    fields = {f.name for f in dataclasses.fields(Case)}
    wind = raw.pop("wind", None)
    if isinstance(wind, dict):
        for k, v in wind.items():
            if k not in _WIND_KEYS:
                raise check.InputError(f"{path}: unknown key [wind].{k} (known: {sorted(_WIND_KEYS)})")
            kw[_WIND_KEYS[k]] = tuple(v) if isinstance(v, list) else v
    elif wind is not None:
        kw["wind"] = wind
    for k, v in dict(raw.pop("switches", {})).items():
        if k not in ("gravity", "centrifugal_stiffening", "rotor_coupling", "fsi"):
            raise check.InputError(f"{path}: unknown key [switches].{k}")
        kw[k] = bool(v)
    if "faults" in raw:
        kw["faults"] = tuple(dict(f) for f in raw.pop("faults"))
    for k, v in raw.items():
        if k not in fields:
            raise check.InputError(f"{path}: unknown key {k!r}")
        kw[k] = tuple(v) if isinstance(v, list) else v
    if "bts" in kw and kw["bts"] is not None:
        kw["bts"] = str((path.parent / kw["bts"]).resolve())
    return Case(**kw).validate()


def _solver(name: str, structural_model: str):
    import diffrax

    from ..numerics.rosenbrock import RosenbrockW
    from .structural_jacobian import StructuralJacobian

    if name == "auto":
        return None
    if name == "rosenbrock-w":
        return RosenbrockW(jacobian=StructuralJacobian())
    return {"tsit5": diffrax.Tsit5, "dopri5": diffrax.Dopri5, "dopri8": diffrax.Dopri8,
            "kvaerno5": diffrax.Kvaerno5, "kencarp4": diffrax.KenCarp4}[name]()


def system_from_case(case: Case, turbine):
    """``(system, initial_state, solver)`` for a :class:`Case` on ``turbine``."""
    import jax
    import numpy as np

    from ..aero.bem import BEMOptions
    from ..control.pitch import PitchSchedule
    from ..structure.assembly import StructureOptions
    from ..structure.faults import IceAccretion, StiffnessLoss
    from ..wind import PowerLawShear, SteadyWind, TurbulenceParams, WindTimeSeries, generate_turbulence, read_bts
    from .build import build_system
    from .integrate import initial_state
    from .rotor_system import CouplingOptions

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
        params = TurbulenceParams(case.wind, hub_height=hub, shear_exponent=case.shear_exponent,
                                  turbulence_intensity=case.turbulence_intensity, duration=case.t_final + 10.0)
        wind = generate_turbulence(params, jax.random.key(int(case.turbulence_seed)))
    else:
        wind = SteadyWind(case.wind)
    if case.shear_exponent > 0 and case.turbulence_seed is None and case.bts is None:
        wind = PowerLawShear(wind, hub_height=hub, exponent=case.shear_exponent)
    if case.pitch_step is not None:
        t, a, b = case.pitch_step
        pitch = PitchSchedule.step(t, np.radians(a), np.radians(b))
    else:
        pitch = PitchSchedule.constant(np.radians(case.pitch))
    faults = []
    for f in case.faults:
        blade, element = int(f["blade"]) - 1, int(f["element"]) - 1
        if f["kind"] == "ice":
            faults.append(IceAccretion(blade, (element,), mass_factor=float(f.get("factor", 2.0))))
        else:
            frac = float(f.get("fraction", 0.5))
            faults.append(StiffnessLoss(blade, (element,), flap_fraction=frac, edge_fraction=frac))
    options = StructureOptions(gravity=case.gravity, centrifugal_stiffening=case.centrifugal_stiffening,
                               rotor_coupling=case.rotor_coupling)
    system = build_system(
        turbine, wind=wind, pitch=pitch, structural_model=case.structural_model, n_elements=case.n_elements,
        n_flap=case.n_flap, n_edge=case.n_edge, structure_options=options,
        coupling=CouplingOptions(fsi=case.fsi), faults=tuple(faults), inflow_model=case.inflow,
        bem_options=BEMOptions(end_nodes=case.end_nodes, drag_in_induction=case.drag_in_induction),
    )
    y0 = initial_state(system, case.rpm * np.pi / 30.0)
    return system, y0, _solver(case.solver, case.structural_model)
