"""Load a turbine from OpenFAST input files.

Reads the parts of an OpenFAST deck that describe the rotor-blade system: the ElastoDyn
main and blade files, the AeroDyn main file (v3 ``AeroDyn15_Dynin`` or v4 layout: only
the airfoil list, table columns and blade file names are used), the AeroDyn blade file,
the airfoil polar files (AirfoilInfo v1.01), and the ServoDyn file (simple variable-speed
torque law).

OpenFAST files are "value  Label  - description" lines with tables in between. The reader
indexes every ``Label`` with its value and line number, so fields are found by name
whatever the input-format generation (the bundled WindPACT deck mixes three), and a missing
or malformed field raises :class:`InputError` naming the file, the line and the field.
We do not use ``openfast-io`` here: its readers walk the files by fixed line positions for
one format version, raise bare ``IndexError``/``ValueError`` without the file or line, and
pull in pandas, deepdiff and ruamel.yaml for what is a small parsing job.
"""

from __future__ import annotations

import os
import re
import shlex
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._validate import InputError
from .airfoil import Airfoil, PolarTable, spline_smoothed
from .model import (
    AeroBlade,
    Drivetrain,
    Environment,
    Rotor,
    StructuralBlade,
    TorqueController,
    Turbine,
)

_LABEL = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\(\d+(,\d+)?\))?$")


def _tokens(line: str) -> list[str]:
    try:
        return shlex.split(line, posix=True)
    except ValueError:  # unbalanced quote: fall back to whitespace split
        return line.split()


@dataclass
class FastFile:
    """One parsed OpenFAST input file.

    Attributes:
        path: the file.
        lines: its lines (without line endings).
        fields: label -> (value token, 1-based line number).
    """

    path: Path
    lines: list[str]
    fields: dict[str, tuple[str, int]]

    @classmethod
    def read(cls, path: str | os.PathLike) -> FastFile:
        """Parse ``path``; a missing or unreadable file is an ``InputError`` naming it."""
        path = Path(path)
        if not path.is_file():
            raise InputError(f"{path}: file not found")
        try:
            text = path.read_text(encoding="utf-8", errors="replace")
        except OSError as err:
            raise InputError(f"{path}: cannot read ({err})") from err
        lines = text.splitlines()
        fields: dict[str, tuple[str, int]] = {}
        for n, line in enumerate(lines, start=1):
            stripped = line.strip()
            if not stripped or stripped.startswith(("!", "#", "---", "===")):
                continue
            tok = _tokens(stripped)
            if len(tok) >= 2 and _LABEL.match(tok[1]):
                fields.setdefault(tok[1].lower(), (tok[0], n))
        return cls(path, lines, fields)

    def _where(self, line: int | None) -> str:
        return f"{self.path}:{line}" if line else str(self.path)

    def has(self, label: str) -> bool:
        """Whether the file has a field ``label`` (case-insensitive, as OpenFAST)."""
        return label.lower() in self.fields

    def line_of(self, label: str) -> int:
        """1-based line of field ``label``; ``InputError`` if it is missing."""
        if not self.has(label):
            raise InputError(f"{self.path}: required field {label!r} not found")
        return self.fields[label.lower()][1]

    def raw(self, label: str) -> str:
        """The value token of field ``label``, unparsed."""
        self.line_of(label)
        return self.fields[label.lower()][0]

    def number(self, label: str, default: float | None = None) -> float:
        """A numeric field; ``default`` is used when the file says "default" (or lacks it)."""
        if not self.has(label):
            if default is not None:
                return float(default)
            raise InputError(f"{self.path}: required field {label!r} not found")
        token, line = self.fields[label.lower()]
        if token.strip('"').lower() == "default":
            if default is None:
                raise InputError(f"{self._where(line)}: field {label!r} is 'default' and has no default here")
            return float(default)
        try:
            value = float(token.replace("D", "E").replace("d", "e"))
        except ValueError:
            raise InputError(f"{self._where(line)}: field {label!r} must be a number, got {token!r}") from None
        if not np.isfinite(value):
            raise InputError(f"{self._where(line)}: field {label!r} must be finite, got {token!r}")
        return value

    def integer(self, label: str) -> int:
        """An integer field; a non-integral number is an ``InputError`` naming file and line."""
        value = self.number(label)
        if value != int(value):
            raise InputError(f"{self._where(self.line_of(label))}: field {label!r} must be an integer, got {value!r}")
        return int(value)

    def flag(self, label: str) -> bool:
        """A True/False field."""
        token = self.raw(label).lower()
        if token in ("true", "t"):
            return True
        if token in ("false", "f"):
            return False
        raise InputError(f"{self._where(self.line_of(label))}: field {label!r} must be True/False, got {token!r}")

    def filename(self, label: str) -> Path:
        """A (quoted) file-name field, resolved relative to this file's folder."""
        return self.path.parent / self.raw(label).strip('"')

    def strings_from(self, label: str, count: int) -> list[str]:
        """The value on the labelled line and the first token of the next ``count-1`` lines
        (AeroDyn's ``AFNames`` list)."""
        start = self.line_of(label)
        out = [self.raw(label)]
        n = start
        while len(out) < count:
            if n >= len(self.lines):
                raise InputError(f"{self._where(start)}: field {label!r} lists {len(out)} of {count} entries")
            line = self.lines[n].strip()
            n += 1
            if line and not line.startswith("!"):
                out.append(_tokens(line)[0])
        return out

    def numeric_rows(self, start: int, n_rows: int, what: str) -> list[list[float]]:
        """``n_rows`` rows of numbers from 0-based line ``start`` on, skipping blank and
        ``!`` comment lines; errors name the file, the line and ``what``."""
        rows: list[list[float]] = []
        n = start
        while len(rows) < n_rows:
            if n >= len(self.lines):
                raise InputError(f"{self.path}: {what} has {len(rows)} rows, expected {n_rows}")
            line = self.lines[n].strip()
            n += 1
            if not line or line.startswith("!"):
                continue
            try:
                rows.append([float(t) for t in line.split()])
            except ValueError:
                raise InputError(f"{self.path}:{n}: {what}: row is not numeric: {line!r}") from None
        return rows

    def table(self, first_header: str, n_rows: int, *, units_line: bool = True,
              after_line: int = 0) -> tuple[list[str], np.ndarray, int]:
        """A numeric table whose header line starts with ``first_header``.

        Returns ``(column names, values of shape (n_rows, n_cols), line of first row)``.
        Comment lines (``!``) inside the table are skipped.
        """
        header_line = None
        for n in range(after_line, len(self.lines)):
            tok = self.lines[n].split()
            if tok and tok[0].lstrip("!") == first_header:
                header_line = n
                break
        if header_line is None:
            raise InputError(f"{self.path}: table with column {first_header!r} not found")
        names = self.lines[header_line].lstrip("! ").split()
        n = header_line + 1 + (1 if units_line else 0)
        first = n + 1
        rows = self.numeric_rows(n, n_rows, f"table {first_header!r} (line {header_line + 1})")
        width = min(len(r) for r in rows)
        if width < len(names):
            short = min(range(len(rows)), key=lambda i: len(rows[i]))
            # allow trailing optional columns only where the file omits them everywhere
            if any(len(r) != width for r in rows):
                raise InputError(
                    f"{self.path}:{first + short}: table {first_header!r} row has {len(rows[short])} "
                    f"columns, expected {len(names)}"
                )
            names = names[:width]
        return names, np.array([r[: len(names)] for r in rows]), first


def _column(file: FastFile, names: list[str], data: np.ndarray, column: str) -> np.ndarray:
    if column not in names:
        raise InputError(f"{file.path}: table column {column!r} not found (have {names})")
    return data[:, names.index(column)]


def read_airfoil(path: str | os.PathLike, columns: tuple[int, int, int, int] = (1, 2, 3, 0)) -> Airfoil:
    """Read an AirfoilInfo v1.01 polar file (first table).

    Args:
        path: the polar file.
        columns: 1-based columns of alpha, Cl, Cd, Cm in the table (0 = absent), as
            AeroDyn's ``InCol_Alfa``, ``InCol_Cl``, ``InCol_Cd``, ``InCol_Cm``.
    """
    f = FastFile.read(path)
    n_alpha = f.integer("NumAlf")
    start = f.line_of("NumAlf")
    rows = f.numeric_rows(start, n_alpha, f"polar table (NumAlf, line {start})")
    table = np.array([r[: max(columns)] for r in rows])
    if table.shape[1] < max(columns):
        raise InputError(f"{f.path}: polar table has {table.shape[1]} columns, need {max(columns)}")

    def col(i):
        return table[:, i - 1] if i > 0 else np.zeros(len(rows))

    alpha_deg = col(columns[0])
    try:
        return Airfoil(f.path.stem, np.radians(alpha_deg), col(columns[1]), col(columns[2]), col(columns[3]))
    except InputError as err:
        raise InputError(f"{f.path}: {err}") from None


def read_aerodyn_blade(path: str | os.PathLike) -> dict[str, np.ndarray]:
    """Read an AeroDyn v15 blade file: span (m, from root), chord (m), twist (deg), airfoil id."""
    f = FastFile.read(path)
    n = f.integer("NumBlNds")
    names, data, first = f.table("BlSpn", n, after_line=f.line_of("NumBlNds"))
    out = {
        "span": _column(f, names, data, "BlSpn"),
        "chord": _column(f, names, data, "BlChord"),
        "twist_deg": _column(f, names, data, "BlTwist"),
        "airfoil_id": _column(f, names, data, "BlAFID"),
    }
    ids = out["airfoil_id"]
    if np.any(ids != np.round(ids)) or np.any(ids < 1):
        i = int(np.flatnonzero((ids != np.round(ids)) | (ids < 1))[0])
        raise InputError(f"{f.path}:{first + i}: BlAFID must be a positive integer, got {ids[i]!r}")
    return out


def read_elastodyn_blade(path: str | os.PathLike) -> StructuralBlade:
    """Read an ElastoDyn blade file into a :class:`StructuralBlade` (adjustment factors
    ``AdjBlMs``, ``AdjFlSt``, ``AdjEdSt`` applied; damping converted from percent)."""
    f = FastFile.read(path)
    n = f.integer("NBlInpSt")
    names, data, _ = f.table("BlFract", n)
    adj_mass, adj_flap, adj_edge = (f.number(k, 1.0) for k in ("AdjBlMs", "AdjFlSt", "AdjEdSt"))
    shapes = {
        key: [f.number(f"{key}({i})") for i in range(2, 7)] for key in ("BldFl1Sh", "BldFl2Sh", "BldEdgSh")
    }
    try:
        return StructuralBlade(
            span_fraction=_column(f, names, data, "BlFract"),
            mass_density=adj_mass * _column(f, names, data, "BMassDen"),
            flap_stiffness=adj_flap * _column(f, names, data, "FlpStff"),
            edge_stiffness=adj_edge * _column(f, names, data, "EdgStff"),
            structural_twist=np.radians(_column(f, names, data, "StrcTwst")),
            flap_damping=(f.number("BldFlDmp(1)") / 100.0, f.number("BldFlDmp(2)") / 100.0),
            edge_damping=(f.number("BldEdDmp(1)") / 100.0,),
            flap_mode_1=shapes["BldFl1Sh"],
            flap_mode_2=shapes["BldFl2Sh"],
            edge_mode_1=shapes["BldEdgSh"],
        )
    except InputError as err:
        raise InputError(f"{f.path}: {err}") from None


def load_openfast(
    fst: str | os.PathLike | None = None,
    *,
    elastodyn: str | os.PathLike | None = None,
    aerodyn: str | os.PathLike | None = None,
    servodyn: str | os.PathLike | None = None,
    name: str | None = None,
    polar_smoothing: str = "linear",
) -> Turbine:
    """Load a :class:`Turbine` from an OpenFAST deck.

    Give either the ``.fst`` main file (which names the ElastoDyn, AeroDyn and ServoDyn
    files), or the component files directly (those given override the ``.fst`` ones).

    Shaft tilt and precone are read as they are in ElastoDyn; the thesis (and our steady
    BEM) assume both are 0.

    ``polar_smoothing``: ``"linear"`` (default) interpolates the polar tables linearly, as
    AeroDyn does; ``"ccblade"`` first smooths them with CCBlade's splines
    (:func:`~jaxrotor.turbine.airfoil.spline_smoothed`), for like-for-like comparisons with
    CCBlade.
    """
    if polar_smoothing not in ("linear", "ccblade"):
        raise InputError(
            f"load_openfast: polar_smoothing must be 'linear' or 'ccblade', got {polar_smoothing!r}"
        )
    env_kw = {}
    if fst is not None:
        main = FastFile.read(fst)
        elastodyn = elastodyn or main.filename("EDFile")
        aerodyn = aerodyn or main.filename("AeroFile")
        if servodyn is None and main.has("ServoFile"):
            servodyn = main.filename("ServoFile")
        env_kw = {
            "air_density": main.number("AirDens", 1.225),
            "kinematic_viscosity": main.number("KinVisc", 1.4639e-5),
            "gravity": main.number("Gravity", 9.80665),
            "speed_of_sound": main.number("SpdSound", 340.3),
        }
        name = name or main.path.stem
    if elastodyn is None or aerodyn is None:
        raise InputError("load_openfast: need an .fst file or both elastodyn= and aerodyn= files")

    ed = FastFile.read(elastodyn)
    ad = FastFile.read(aerodyn)
    if not env_kw:
        env_kw = {
            "air_density": ad.number("AirDens", 1.225),
            "kinematic_viscosity": ad.number("KinVisc", 1.4639e-5),
        }

    n_blades = ed.integer("NumBl")
    tilt = np.radians(ed.number("ShftTilt"))
    hub_height = ed.number("TowerHt") + ed.number("Twr2Shft") + ed.number("OverHang") * np.sin(tilt)
    rotor = Rotor(
        n_blades=n_blades,
        hub_radius=ed.number("HubRad"),
        tip_radius=ed.number("TipRad"),
        precone=np.radians(ed.number("PreCone(1)")),
        shaft_tilt=tilt,
        hub_height=hub_height,
        hub_mass=ed.number("HubMass", 0.0),
        hub_inertia=ed.number("HubIner"),
    )
    drivetrain = Drivetrain(
        gearbox_ratio=ed.number("GBRatio"),
        gearbox_efficiency=ed.number("GBoxEff", 100.0) / 100.0,
        generator_inertia=ed.number("GenIner"),
        torsional_stiffness=ed.number("DTTorSpr"),
        torsional_damping=ed.number("DTTorDmp"),
    )
    structural_blade = read_elastodyn_blade(ed.filename("BldFile(1)"))

    # Airfoils: AeroDyn main file lists them; the blade file refers to them by 1-based id.
    n_af = ad.integer("NumAFfiles")
    af_files = [ad.path.parent / s.strip('"') for s in ad.strings_from("AFNames", n_af)]
    columns = tuple(int(ad.number(k, d)) for k, d in
                    (("InCol_Alfa", 1), ("InCol_Cl", 2), ("InCol_Cd", 3), ("InCol_Cm", 0)))
    airfoils = [read_airfoil(p, columns) for p in af_files]
    if polar_smoothing == "ccblade":
        airfoils = [spline_smoothed(af) for af in airfoils]
    blade_file = ad.filename("ADBlFile(1)")
    nodes = read_aerodyn_blade(blade_file)
    try:
        polars = PolarTable.from_airfoils(airfoils, (nodes["airfoil_id"] - 1).astype(int))
    except InputError as err:
        raise InputError(f"{blade_file}: {err}") from None
    try:
        aero_blade = AeroBlade(
            radius=rotor.hub_radius + nodes["span"],
            chord=nodes["chord"],
            twist=np.radians(nodes["twist_deg"]),
            polars=polars,
        )
    except InputError as err:
        raise InputError(f"{blade_file}: {err} (AeroBlade index i is table row i + 1)") from None

    controller = None
    if servodyn is not None:
        sd = FastFile.read(servodyn)
        rpm = np.pi / 30.0
        controller = TorqueController(
            region2_gain=sd.number("VS_Rgn2K") / rpm**2,
            rated_generator_speed=sd.number("VS_RtGnSp") * rpm,
            rated_generator_torque=sd.number("VS_RtTq"),
            slip=sd.number("VS_SlPc") / 100.0,
            generator_efficiency=sd.number("GenEff") / 100.0,
        )

    return Turbine(
        name=name or Path(elastodyn).stem,
        rotor=rotor,
        aero_blade=aero_blade,
        structural_blade=structural_blade,
        drivetrain=drivetrain,
        controller=controller,
        environment=Environment(**env_kw),
    )
