"""Load a turbine from OpenFAST input files.

Reads the parts of an OpenFAST deck that describe the rotor-blade system: the ElastoDyn
main and blade files, the AeroDyn main file (v3 ``AeroDyn15_Dynin`` or v4 layout: only
the airfoil list, table columns and blade file names are used), the AeroDyn blade file,
the airfoil polar files (AirfoilInfo v1.01), and the ServoDyn file (simple variable-speed
torque law).

OpenFAST files are "value  Label  - description" lines with tables in between. The reader
indexes every ``Label`` with its value and line number, so fields are found by name
whatever the input-format generation (the bundled WindPACT deck mixes three), and a missing
or malformed field raises :class:`jaxrotor.InputError` naming the file, the line and the field.
We do not use ``openfast-io`` here: its readers walk the files by fixed line positions for
one format version, raise bare ``IndexError``/``ValueError`` without the file or line, and
pull in pandas, deepdiff and ruamel.yaml for what is a small parsing job.

Validation speaks the deck's language: every message names the file, the 1-based line (as
an editor counts it), the deck field (``HubRad``, ``BMassDen (row 3)``) and the value as it
is written there. Besides the rules OpenFAST itself enforces (counts that match their
tables, a field given once, mode shapes that sum to 1, ...), the values are checked against
the physical bounds of :mod:`jaxrotor.turbine.plausibility`: an impossible value raises
:class:`jaxrotor.InputError`, an unusual one warns with :class:`~jaxrotor.errors.PlausibilityWarning`.
"""

from __future__ import annotations

import math
import os
import re
import shlex
import sys
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._validate import InputError, fortran_number, one_of
from ..errors import PlausibilityWarning
from . import plausibility as plaus
from ._airfoil import Airfoil, PolarTable, spline_smoothed
from ._model import (
    AeroBlade,
    Drivetrain,
    Environment,
    Rotor,
    StructuralBlade,
    TorqueController,
    Turbine,
)

_LABEL = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\(\d+(,\d+)?\))?$")
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def _tokens(line: str) -> list[str]:
    try:
        return shlex.split(line, posix=True)
    except ValueError:  # unbalanced quote: fall back to whitespace split
        return line.split()


def _split_lines(text: str) -> list[str]:
    """Lines as an editor counts them: one per ``\\n``, trailing carriage returns dropped.

    ``str.splitlines`` would also break at every ``\\r`` (and at form feeds and other
    separators), so a file written with ``\\r\\r\\n`` endings (a CRLF file converted twice)
    would get two lines per line and every message would point at the wrong line. Files
    with no ``\\n`` at all (classic Mac ``\\r``) are split at ``\\r``.
    """
    if "\n" not in text:
        return text.splitlines()
    lines = text.split("\n")
    if lines[-1] == "":
        lines.pop()
    return [line.rstrip("\r") for line in lines]


def _is_separator(line: str) -> bool:
    return line.startswith(("---", "===")) or line[:3].upper() == "END"


def _is_field_line(tok: list[str]) -> bool:
    """A "value Label ..." line (the second token is a label)."""
    return len(tok) >= 2 and bool(_LABEL.match(tok[1]))


@dataclass(frozen=True)
class DeckValue:
    """One value of a deck with where it is written, for messages.

    Attributes:
        file: the file.
        line: 1-based line (None for a default the file does not give).
        field: the deck field as messages name it (``"HubRad"``, ``"BMassDen (row 3)"``).
        token: the value as written in the file.
        value: the number.
        name: the bare field name (``"BMassDen"``), for the expected-range text.
    """

    file: Path
    line: int | None
    field: str
    token: str
    value: float
    name: str

    @property
    def where(self) -> str:
        """``file:line`` (or the file alone for a default)."""
        return f"{self.file}:{self.line}" if self.line else str(self.file)


@dataclass
class DeckTable:
    """A numeric table of a deck file, with the tokens and the line of every row.

    Attributes:
        file: the file it is in.
        names: column names (header line).
        values: the numbers, shape (rows, columns).
        tokens: the values as written, per row.
        lines: the 1-based line of each row.
        header_line: the 1-based line of the header.
    """

    file: FastFile
    names: list[str]
    values: np.ndarray
    tokens: list[list[str]]
    lines: list[int]
    header_line: int

    def has(self, name: str) -> bool:
        """Whether the table has column ``name``.

        Args:
            name: the column name.

        Returns:
            ``True`` if the header lists it.
        """
        return name in self.names

    def column(self, name: str) -> np.ndarray:
        """One column of the table.

        Args:
            name: the column name.

        Returns:
            The column's numbers, shape (rows,).

        Raises:
            InputError: the column is missing (the message names the header line).
        """
        if name not in self.names:
            raise InputError(
                f"{self.file.path}:{self.header_line}: table column {name!r} not found (have {self.names})"
            )
        return self.values[:, self.names.index(name)]

    def cell(self, name: str, row: int) -> DeckValue:
        """One cell of the table, with its line and token.

        Args:
            name: the column name.
            row: the 0-based row.

        Returns:
            The :class:`DeckValue`, its field named ``"name (row n)"`` (1-based ``n``).
        """
        j = self.names.index(name)
        return DeckValue(self.file.path, self.lines[row], f"{name} (row {row + 1})", self.tokens[row][j],
                         float(self.values[row, j]), name)


@dataclass
class FastFile:
    """One parsed OpenFAST input file.

    Attributes:
        path: the file.
        lines: its lines (without line endings), as an editor counts them.
        fields: label -> (value token, 1-based line number) of the first occurrence.
        occurrences: label -> every (label as written, value token, line) that could be a
            field (table headers and output lists excluded), for :meth:`check_unique`.
    """

    path: Path
    lines: list[str]
    fields: dict[str, tuple[str, int]]
    occurrences: dict[str, list[tuple[str, str, int]]] = field(default_factory=dict)

    @classmethod
    def read(cls, path: str | os.PathLike) -> FastFile:
        """Parse an OpenFAST input file.

        Args:
            path: the file.

        Returns:
            The parsed :class:`FastFile`.

        Raises:
            InputError: the file is missing or unreadable (the message names it).
        """
        path = Path(path)
        if not path.is_file():
            raise InputError(f"{path}: file not found")
        try:
            # bytes, not read_text: universal newlines would turn "\r\r\n" into two lines
            text = path.read_bytes().decode("utf-8", errors="replace")
        except OSError as err:
            raise InputError(f"{path}: cannot read ({err})") from err
        lines = _split_lines(text)
        fields: dict[str, tuple[str, int]] = {}
        occurrences: dict[str, list[tuple[str, str, int]]] = {}
        in_outlist = False
        for n, line in enumerate(lines, start=1):
            stripped = line.strip()
            outlist = in_outlist
            if in_outlist and stripped[:3].upper() == "END":
                in_outlist = False
            if not stripped or stripped.startswith(("!", "#", "---", "===")):
                continue
            tok = _tokens(stripped)
            if any(t.lower().startswith("outlist") for t in tok[:2]):
                in_outlist = True
            if len(tok) >= 2 and _LABEL.match(tok[1]):
                fields.setdefault(tok[1].lower(), (tok[0], n))
                # not fields, for the duplicate check: OutList entries (channel names, maybe
                # unquoted and repeated), table headers ("BlSpn BlCrvAC BlSwpAC ..."), END lines
                # and the title (line 2 of every OpenFAST file is free text)
                header = len(tok) >= 3 and all(_NAME.match(t) for t in tok[:3])
                if not (n <= 2 or outlist or header or stripped[:3].upper() == "END"):
                    occurrences.setdefault(tok[1].lower(), []).append((tok[1], tok[0], n))
        return cls(path, lines, fields, occurrences)

    def _where(self, line: int | None) -> str:
        return f"{self.path}:{line}" if line else str(self.path)

    def check_unique(self, start: int = 1, stop: int | None = None) -> None:
        """Check that every field between two lines is given once.

        OpenFAST reads its files line by line in a fixed order, so a field written twice
        is a mistake (an edit pasted instead of replacing); we index fields by name and
        would silently use the first.

        Args:
            start: the first 1-based line checked.
            stop: the 1-based line after the last one checked (None: the end of the file).

        Raises:
            InputError: a field is given twice (the message names both lines).
        """
        stop = stop or len(self.lines) + 1
        twice = []
        for occ in self.occurrences.values():
            inside = [o for o in occ if start <= o[2] < stop]
            if len(inside) > 1:
                twice.append((inside[1][2], inside[0], inside[1]))
        if twice:
            _, (label, tok1, n1), (_, tok2, n2) = min(twice)
            raise InputError(
                f"{self.path}:{n2}: field {label!r} is given twice, at line {n1} ({tok1}) and at line {n2} "
                f"({tok2}); OpenFAST reads fields in order, so one of them is misplaced: delete it"
            )

    def has(self, label: str) -> bool:
        """Whether the file has a field.

        Args:
            label: the field label (case-insensitive, as OpenFAST).

        Returns:
            ``True`` if the file gives it.
        """
        return label.lower() in self.fields

    def line_of(self, label: str) -> int:
        """The line of a field.

        Args:
            label: the field label.

        Returns:
            The 1-based line of its first occurrence.

        Raises:
            InputError: the field is missing.
        """
        if not self.has(label):
            raise InputError(f"{self.path}: required field {label!r} not found")
        return self.fields[label.lower()][1]

    def raw(self, label: str) -> str:
        """The value token of a field, unparsed.

        Args:
            label: the field label.

        Returns:
            The token as written.

        Raises:
            InputError: the field is missing.
        """
        self.line_of(label)
        return self.fields[label.lower()][0]

    def number(self, label: str, default: float | None = None) -> float:
        """A numeric field.

        Args:
            label: the field label.
            default: the value used when the file says "default" or lacks the field
                (None: the field is required).

        Returns:
            The number (Fortran ``D`` exponents read too).

        Raises:
            InputError: the field is missing or "default" without a default, not a
                number, or not finite.
        """
        if not self.has(label):
            if default is not None:
                return float(default)
            raise InputError(f"{self.path}: required field {label!r} not found")
        token, line = self.fields[label.lower()]
        if token.strip('"').lower() == "default":
            if default is None:
                raise InputError(f"{self._where(line)}: field {label!r} is 'default' and has no default here")
            return float(default)
        value = fortran_number(token)
        if value is None:
            raise InputError(f"{self._where(line)}: field {label!r} must be a number, got {token!r}")
        if not np.isfinite(value):
            raise InputError(f"{self._where(line)}: field {label!r} must be finite, got {token!r}")
        return value

    def value(self, label: str, default: float | None = None) -> DeckValue:
        """A numeric field with its line and token.

        Args:
            label: the field label.
            default: as for :meth:`number`.

        Returns:
            The :class:`DeckValue` (line None for a default the file does not give).

        Raises:
            InputError: as :meth:`number`.
        """
        x = self.number(label, default)
        if not self.has(label):
            return DeckValue(self.path, None, label, f"{default:g} (default: not in the file)", x, label)
        token, line = self.fields[label.lower()]
        return DeckValue(self.path, line, label, token, x, label)

    def integer(self, label: str) -> int:
        """An integer field.

        Args:
            label: the field label.

        Returns:
            The integer.

        Raises:
            InputError: the field is missing, not a number or not integral (the message
                names file and line).
        """
        value = self.number(label)
        if value != int(value):
            raise InputError(f"{self._where(self.line_of(label))}: field {label!r} must be an integer, got {value!r}")
        return int(value)

    def flag(self, label: str) -> bool:
        """A True/False field (``True``, ``T``, ``False``, ``F``, any case).

        Args:
            label: the field label.

        Returns:
            The flag.

        Raises:
            InputError: the field is missing or not True/False.
        """
        token = self.raw(label).lower()
        if token in ("true", "t"):
            return True
        if token in ("false", "f"):
            return False
        raise InputError(f"{self._where(self.line_of(label))}: field {label!r} must be True/False, got {token!r}")

    def filename(self, label: str) -> Path:
        """A (quoted) file-name field, resolved relative to this file's folder.

        Args:
            label: the field label.

        Returns:
            The path (not checked to exist).
        """
        return self.path.parent / self.raw(label).strip('"')

    def open(self, label: str) -> FastFile:
        """Read the file that a field names.

        Args:
            label: the field label.

        Returns:
            The parsed :class:`FastFile`.

        Raises:
            InputError: the file is missing (the message names this file, the line, the
                field and the name as written).
        """
        path = self.filename(label)
        if not path.is_file():
            raise InputError(
                f"{self._where(self.line_of(label))}: {label} = \"{self.raw(label)}\": file not found ({path})"
            )
        return FastFile.read(path)

    def list_entries(self, label: str, count: int) -> list[tuple[str, int]]:
        """The entries of a list field, with their lines.

        The value on the labelled line and the first token of the lines after it
        (AeroDyn's ``AFNames``). The list ends at a section separator, an ``END`` line or
        the next labelled field, so a count larger than the list never reads a separator
        as an entry.

        Args:
            label: the field label.
            count: the most entries to read.

        Returns:
            Up to ``count`` ``(token, 1-based line)`` pairs.
        """
        start = self.line_of(label)
        out = [(self.raw(label), start)]
        for n in range(start, len(self.lines)):
            if len(out) >= count:
                break
            line = self.lines[n].strip()
            if not line or line.startswith(("!", "#")):
                continue
            tok = _tokens(line)
            if _is_separator(line) or _is_field_line(tok):
                break
            out.append((tok[0], n + 1))
        return out[:count]

    def strings_from(self, label: str, count: int) -> list[str]:
        """The tokens of a list field (AeroDyn's ``AFNames`` list).

        Args:
            label: the field label.
            count: the number of entries.

        Returns:
            The value on the labelled line and the first token of the next ``count - 1``
            lines.

        Raises:
            InputError: the list ends before ``count`` entries.
        """
        entries = self.list_entries(label, count)
        if len(entries) < count:
            raise InputError(
                f"{self._where(self.line_of(label))}: field {label!r} lists {len(entries)} of {count} entries"
            )
        return [t for t, _ in entries]

    def _rows(self, start: int, n_rows: int, *, count: DeckValue | None = None, what: str = "table",
              names: dict[int, str] | None = None) -> tuple[list[list[float]], list[list[str]], list[int]]:
        """``n_rows`` numeric rows from 0-based line ``start`` on (blank and ``!`` lines
        skipped): (numbers, tokens, 1-based lines). ``count`` is the field that declares the
        number of rows (for messages), ``names`` the column names by 0-based index."""
        names = names or {}
        rows: list[list[float]] = []
        toks: list[list[str]] = []
        lines: list[int] = []

        def short(extra: str = "") -> InputError:
            span = f" (lines {lines[0]}-{lines[-1]})" if lines else ""
            if count is None:
                return InputError(f"{self.path}: {what} has {len(rows)} rows, expected {n_rows}{span}{extra}")
            return InputError(f"{count.where}: {count.field} = {count.token} but the table has only "
                              f"{len(rows)} rows{span}{extra}")

        def cell(j: int) -> str:
            return f"{names.get(j, f'column {j + 1}')} (row {len(rows) + 1})"

        n = start
        while len(rows) < n_rows:
            if n >= len(self.lines):
                raise short()
            line = self.lines[n].strip()
            n += 1
            if not line or line.startswith("!"):
                continue
            tok = line.split()
            vals = [fortran_number(t) for t in tok]
            bad = [j for j, v in enumerate(vals) if v is None]
            if not bad:
                for j, v in enumerate(vals):
                    if not math.isfinite(v):
                        raise InputError(f"{self.path}:{n}: {cell(j)} = {tok[j]} is not a finite number")
                rows.append(vals)
                toks.append(tok)
                lines.append(n)
                continue
            # the table ended early (a separator, the next field) or one cell is a typo
            if _is_separator(line) or _is_field_line(_tokens(line)) or 2 * len(bad) > len(tok):
                raise short(f"; line {n} is not a table row: {line[:60]!r}")
            raise InputError(f"{self.path}:{n}: {cell(bad[0])} = {tok[bad[0]]!r} is not a number")
        if count is not None and rows:
            self._extra_rows(n, count, lines, len(toks[-1]))
        return rows, toks, lines

    def _extra_rows(self, start: int, count: DeckValue, lines: list[int], width: int) -> None:
        """Numeric rows of the table's width below its declared ``count`` rows.

        OpenFAST reads exactly the declared number of rows and ignores the rest, so rows
        that continue the table mean the count is short and the last rows (the blade tip,
        say) are dropped: an ``InputError``. Rows set apart from the table by a blank or
        comment line look deliberately left there (ROSCO's NREL 5 MW blade file keeps an
        old tip node below a comment), and are only warned about.
        """
        extra, apart = [], False
        for m in range(start, len(self.lines)):
            line = self.lines[m].strip()
            if not line or line.startswith("!"):
                apart = apart or not extra
                continue
            tok = line.split()
            if len(tok) != width or any(fortran_number(t) is None for t in tok):
                break
            extra.append(m + 1)
        if not extra:
            return
        if not apart:
            raise InputError(
                f"{count.where}: {count.field} = {count.token} but the table lists {len(lines) + len(extra)} "
                f"rows (lines {lines[0]}-{extra[-1]}): the last {len(extra)} would be ignored"
            )
        rows = "1 more table row follows" if len(extra) == 1 else f"{len(extra)} more table rows follow"
        _warn(f"{count.where}: {count.field} = {count.token} is unusual: {rows} after a blank or comment line "
              f"(lines {extra[0]}-{extra[-1]}); OpenFAST ignores them")

    def numeric_rows(self, start: int, n_rows: int, what: str) -> list[list[float]]:
        """Rows of numbers, skipping blank and ``!`` comment lines.

        Args:
            start: the 0-based line to start from.
            n_rows: the number of rows.
            what: the table's name, for messages.

        Returns:
            The rows, each a list of numbers.

        Raises:
            InputError: fewer rows, or a cell that is not a finite number (the message
                names the file, the line and ``what``).
        """
        return self._rows(start, n_rows, what=what)[0]

    def read_table(self, first_header: str, n_rows: int, *, units_line: bool = True, after_line: int = 0,
                   count: DeckValue | None = None) -> DeckTable:
        """A numeric table whose header line starts with ``first_header``.

        Trailing optional columns may be missing where the file omits them in every row.

        Args:
            first_header: name of the first column.
            n_rows: number of rows.
            units_line: whether a units line follows the header.
            after_line: 0-based line to start looking for the header from.
            count: the field that declares ``n_rows`` (for messages, and to detect more
                rows in the file than declared).

        Returns:
            The :class:`DeckTable`.

        Raises:
            InputError: no such header, too few rows (or rows continuing the table beyond
                ``count``), a non-number, or rows of unequal width.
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
        rows, toks, lines = self._rows(n, n_rows, count=count, what=f"table {first_header!r} (line {header_line + 1})",
                                       names=dict(enumerate(names)))
        width = min(len(r) for r in rows)
        if width < len(names):
            short = min(range(len(rows)), key=lambda i: len(rows[i]))
            # allow trailing optional columns only where the file omits them everywhere
            if any(len(r) != width for r in rows):
                raise InputError(
                    f"{self.path}:{lines[short]}: table {first_header!r} row has {len(rows[short])} "
                    f"columns, expected {len(names)}"
                )
            names = names[:width]
        return DeckTable(self, names, np.array([r[: len(names)] for r in rows]), toks, lines, header_line + 1)

    def table(self, first_header: str, n_rows: int, *, units_line: bool = True,
              after_line: int = 0) -> tuple[list[str], np.ndarray, int]:
        """A numeric table whose header line starts with ``first_header``.

        Comment lines (``!``) inside the table are skipped.

        Args:
            first_header: name of the first column.
            n_rows: number of rows.
            units_line: whether a units line follows the header.
            after_line: 0-based line to start looking for the header from.

        Returns:
            ``(column names, values of shape (n_rows, n_cols), 1-based line of the first
            row)``.

        Raises:
            InputError: as :meth:`read_table`.
        """
        t = self.read_table(first_header, n_rows, units_line=units_line, after_line=after_line)
        return t.names, t.values, t.lines[0]


# --- reporting -------------------------------------------------------------------------------

def _stacklevel() -> int:
    """Stack level of the first caller outside this package folder (for ``warnings.warn``)."""
    here = os.path.dirname(os.path.abspath(__file__))
    frame, level = sys._getframe(1), 1  # the frame that calls warnings.warn is level 1
    while frame is not None and os.path.dirname(os.path.abspath(frame.f_code.co_filename)) == here:
        frame, level = frame.f_back, level + 1
    return level


def _warn(message: str) -> None:
    warnings.warn(message, PlausibilityWarning, stacklevel=_stacklevel())


def _shown(v: DeckValue, unit: str) -> str:
    u = f" {unit}" if unit and unit != "-" else ""
    return f"{v.field} = {v.token}{u}"


def _judge(v: DeckValue, bounds: plaus.Bounds, *, factor: DeckValue | None = None, note: str = "") -> None:
    """Raise (impossible) or warn (unusual) when ``v`` (times ``factor``) leaves ``bounds``."""
    x = v.value * (factor.value if factor is not None else 1.0)
    kind = bounds.judge(x)
    if kind is None:
        return
    shown = _shown(v, bounds.unit)
    if factor is not None and factor.value != 1.0:
        shown += f" x {factor.field} = {factor.token} (line {factor.line})"
    message = f"{v.where}: {shown} is {kind}: expected {bounds.expected(v.name, kind)}{note}"
    if kind == "impossible":
        raise InputError(message)
    _warn(message)


def _judge_column(table: DeckTable, name: str, bounds: plaus.Bounds, *, factor: DeckValue | None = None,
                  skip_zero: bool = False) -> None:
    """:func:`_judge` over a column: the first impossible cell raises; unusual cells give
    one warning (the first, and how many more)."""
    if not table.has(name):
        return
    scale = factor.value if factor is not None else 1.0
    values = table.column(name) * scale
    kinds = [None if (skip_zero and x == 0.0) else bounds.judge(float(x)) for x in values]
    for kind in ("impossible", "unusual"):
        rows = [i for i, k in enumerate(kinds) if k == kind]
        if rows:
            more = f" (and {len(rows) - 1} more rows)" if len(rows) > 1 else ""
            _judge(table.cell(name, rows[0]), bounds, factor=factor, note=more)


def _require(v: DeckValue, ok: bool, expected: str, unit: str = "") -> None:
    """Raise an ``InputError`` "``v`` is impossible: expected ..." unless ``ok``."""
    if not ok:
        raise InputError(f"{v.where}: {_shown(v, unit)} is impossible: expected {expected}")


def _count(f: FastFile, label: str, minimum: int, why: str) -> tuple[int, DeckValue]:
    """A row-count field (``NumAlf``, ``NumBlNds``, ``NBlInpSt``), at least ``minimum``."""
    n = f.integer(label)
    v = f.value(label)
    _require(v, n >= minimum, f"{label} >= {minimum} ({why})")
    return n, v


# --- airfoils ----------------------------------------------------------------------------------

_POLAR_FIELDS = ("Alpha", "Cl", "Cd", "Cm")
_INCOL_FIELDS = ("InCol_Alfa", "InCol_Cl", "InCol_Cd", "InCol_Cm")


def _read_polar(f: FastFile, columns: tuple[int, int, int, int],
                incol: tuple[DeckValue, ...] | None = None) -> Airfoil:
    """The first polar table of AirfoilInfo file ``f``, checked (see :func:`read_airfoil`)."""
    if f.has("NumTabs") and f.integer("NumTabs") > 1 and f.has("Re"):
        # every table repeats Re, UserProp, the UA constants and NumAlf: check the header only
        f.check_unique(stop=f.line_of("Re"))
    else:
        f.check_unique()
    n_alpha, count = _count(f, "NumAlf", 2, "the table must cover -180..180 deg")
    names = {c - 1: name for c, name in zip(columns, _POLAR_FIELDS) if c > 0}
    rows, toks, lines = f._rows(f.line_of("NumAlf"), n_alpha, count=count, names=names)
    need = max(columns)
    for i, r in enumerate(rows):
        if len(r) < need:
            k = columns.index(need)
            source = f" ({incol[k].where})" if incol is not None else ""
            raise InputError(f"{f.path}:{lines[i]}: polar row {i + 1} has {len(r)} columns, but "
                             f"{_INCOL_FIELDS[k]} = {need}{source} reads column {need}")
    table = np.array([r[:need] for r in rows])
    used = [(name, c) for c, name in zip(columns, _POLAR_FIELDS) if c > 0]
    deck = DeckTable(f, [name for name, _ in used], table[:, [c - 1 for _, c in used]],
                     [[t[c - 1] for _, c in used] for t in toks], lines, count.line)

    alpha = deck.column("Alpha")
    first, last = deck.cell("Alpha", 0), deck.cell("Alpha", len(rows) - 1)
    _require(first, abs(np.radians(alpha[0]) + np.pi) <= plaus.ALPHA_END_TOL,
             "-180 deg in the first row (AeroDyn's polars cover the full circle, -180..180 deg)", "deg")
    _require(last, abs(np.radians(alpha[-1]) - np.pi) <= plaus.ALPHA_END_TOL,
             "180 deg in the last row (AeroDyn's polars cover the full circle, -180..180 deg)", "deg")
    for i in range(1, len(alpha)):
        prev = deck.cell("Alpha", i - 1)
        _require(deck.cell("Alpha", i), alpha[i] > alpha[i - 1],
                 f"Alpha above {prev.field} = {prev.token} deg (line {prev.line}): the angles must increase", "deg")
    _judge_column(deck, "Cl", plaus.CL)
    _judge_column(deck, "Cd", plaus.CD)
    _judge_column(deck, "Cm", plaus.CM)
    if f.has("RelThickness") and f.raw("RelThickness").strip('"').lower() != "default":
        _judge(f.value("RelThickness"), plaus.THICKNESS)

    def col(i):
        return table[:, i - 1] if i > 0 else np.zeros(len(rows))

    try:
        return Airfoil(f.path.stem, np.radians(col(columns[0])), col(columns[1]), col(columns[2]), col(columns[3]))
    except InputError as err:  # the checks above should leave the model nothing to reject
        raise InputError(f"{f.path}: {err}") from None


def read_airfoil(path: str | os.PathLike, columns: tuple[int, int, int, int] = (1, 2, 3, 0)) -> Airfoil:
    """Read an AirfoilInfo v1.01 polar file (first table).

    Args:
        path: the polar file.
        columns: 1-based columns of alpha, Cl, Cd, Cm in the table (0 = absent), as
            AeroDyn's ``InCol_Alfa``, ``InCol_Cl``, ``InCol_Cd``, ``InCol_Cm``; a tuple
            of four.

    Returns:
        The :class:`Airfoil` (alpha in rad).

    Raises:
        InputError: the file is missing or malformed (``NumAlf`` not matching its table,
            a field given twice, a non-number), or a value is impossible (angles not
            increasing from -180 to 180 deg, ``|Cl|`` > 6, ``Cd`` < 0 or > 6, ...: see
            :mod:`jaxrotor.turbine.plausibility`). The message names file, line, field
            and value as written.

    Warns:
        PlausibilityWarning: a value is possible but unusual (``|Cl|`` > 3, ``Cd`` > 3, ...).
    """
    return _read_polar(FastFile.read(path), tuple(int(c) for c in columns))


# --- AeroDyn blade -------------------------------------------------------------------------------

def _read_aerodyn_blade(f: FastFile) -> tuple[dict[str, np.ndarray], DeckTable]:
    """The AeroDyn blade table of ``f``, with the checks that need this file only."""
    f.check_unique()
    n, count = _count(f, "NumBlNds", 2, "AeroDyn needs two nodes per blade at least")
    table = f.read_table("BlSpn", n, after_line=f.line_of("NumBlNds"), count=count)
    span, chord = table.column("BlSpn"), table.column("BlChord")
    twist, ids = table.column("BlTwist"), table.column("BlAFID")
    _require(table.cell("BlSpn", 0), abs(span[0]) <= plaus.SPAN_START_TOL,
             "BlSpn = 0 in the first row (AeroDyn: the span is measured from the blade root)", "m")
    for i in range(1, n):
        prev = table.cell("BlSpn", i - 1)
        _require(table.cell("BlSpn", i), span[i] > span[i - 1],
                 f"BlSpn above {prev.field} = {prev.token} m (line {prev.line}): the nodes must run root to tip",
                 "m")
    _judge_column(table, "BlChord", plaus.chord(float(span[-1] - span[0])))
    _judge_column(table, "BlTwist", plaus.TWIST)
    for i in range(n):
        _require(table.cell("BlAFID", i), ids[i] == np.round(ids[i]) and ids[i] >= 1,
                 "a positive integer (an index into AeroDyn's airfoil list, AFNames)")
    _judge_column(table, "t_c", plaus.THICKNESS, skip_zero=True)  # 0: not given
    nodes = {"span": span, "chord": chord, "twist_deg": twist, "airfoil_id": ids}
    return nodes, table


def read_aerodyn_blade(path: str | os.PathLike) -> dict[str, np.ndarray]:
    """Read an AeroDyn v15 blade file.

    Args:
        path: the blade file.

    Returns:
        ``{"span": m from the root, "chord": m, "twist_deg": deg, "airfoil_id": 1-based}``.

    Raises:
        InputError: the file is missing or malformed (``NumBlNds`` not matching the table,
            a field given twice), or a value is impossible (``BlSpn`` not starting at 0 or
            not increasing, ``BlChord`` <= 0 or longer than the blade, ``|BlTwist|`` > 90
            deg, ``BlAFID`` not a positive integer). The message names file, line, field
            and value as written.

    Warns:
        PlausibilityWarning: ``|BlTwist|`` > 45 deg, ``t_c`` > 1.
    """
    return _read_aerodyn_blade(FastFile.read(path))[0]


# --- ElastoDyn blade -------------------------------------------------------------------------------

_MODE_SHAPES = ("BldFl1Sh", "BldFl2Sh", "BldEdgSh")
_ADJUST = {"BMassDen": "AdjBlMs", "FlpStff": "AdjFlSt", "EdgStff": "AdjEdSt"}


@dataclass
class _ElastoDynBlade:
    """An ElastoDyn blade file, read and checked, before it becomes a StructuralBlade."""

    file: FastFile
    table: DeckTable
    adjust: dict[str, DeckValue]  # column -> its adjustment factor
    damping: tuple[DeckValue, DeckValue, DeckValue]  # BldFlDmp(1), BldFlDmp(2), BldEdDmp(1)
    shapes: dict[str, list[float]]

    def check_stiffness_per_mass(self, max_chord: float | None) -> None:
        """``FlpStff / BMassDen`` and ``EdgStff / BMassDen`` within
        :func:`~jaxrotor.turbine.plausibility.stiffness_per_mass` (the upper bounds need the
        widest chord)."""
        t, bounds = self.table, plaus.stiffness_per_mass(max_chord)
        mass = t.column("BMassDen") * self.adjust["BMassDen"].value
        for name in ("FlpStff", "EdgStff"):
            ratio = t.column(name) * self.adjust[name].value / mass
            kinds = [bounds.judge(float(x)) for x in ratio]
            for kind in ("impossible", "unusual"):
                rows = [i for i, k in enumerate(kinds) if k == kind]
                if rows:
                    i = rows[0]
                    ei, m = t.cell(name, i), t.cell("BMassDen", i)
                    v = DeckValue(t.file.path, ei.line, f"{ei.field} / {m.field}",
                                  f"{ei.token} / {m.token} = {ratio[i]:.4g}", float(ratio[i]), f"{name}/BMassDen")
                    more = f" (and {len(rows) - 1} more rows)" if len(rows) > 1 else ""
                    _judge(v, bounds, note=more)

    def structural_blade(self) -> StructuralBlade:
        """The :class:`StructuralBlade` (adjustment factors applied, damping as fractions)."""
        t, adj = self.table, self.adjust
        try:
            return StructuralBlade(
                span_fraction=t.column("BlFract"),
                mass_density=adj["BMassDen"].value * t.column("BMassDen"),
                flap_stiffness=adj["FlpStff"].value * t.column("FlpStff"),
                edge_stiffness=adj["EdgStff"].value * t.column("EdgStff"),
                structural_twist=np.radians(t.column("StrcTwst")),
                flap_damping=(self.damping[0].value / 100.0, self.damping[1].value / 100.0),
                edge_damping=(self.damping[2].value / 100.0,),
                flap_mode_1=self.shapes["BldFl1Sh"],
                flap_mode_2=self.shapes["BldFl2Sh"],
                edge_mode_1=self.shapes["BldEdgSh"],
            )
        except InputError as err:  # the checks above should leave the model nothing to reject
            raise InputError(f"{self.file.path}: {err}") from None


def _read_elastodyn_blade(f: FastFile) -> _ElastoDynBlade:
    """The ElastoDyn blade file ``f`` with the checks that need this file only."""
    f.check_unique()
    n, count = _count(f, "NBlInpSt", 2, "stations at the root, BlFract 0, and at the tip, BlFract 1")
    table = f.read_table("BlFract", n, count=count)
    for name in ("BlFract", "StrcTwst", "BMassDen", "FlpStff", "EdgStff"):
        table.column(name)  # a missing column is named before any value check
    frac = table.column("BlFract")
    _require(table.cell("BlFract", 0), frac[0] == 0.0, "BlFract = 0 in the first row (ElastoDyn: the blade root)")
    _require(table.cell("BlFract", n - 1), frac[-1] == 1.0, "BlFract = 1 in the last row (ElastoDyn: the blade tip)")
    for i in range(1, n):
        prev = table.cell("BlFract", i - 1)
        _require(table.cell("BlFract", i), frac[i] > frac[i - 1],
                 f"BlFract above {prev.field} = {prev.token} (line {prev.line}): the stations must run root to tip")
    _judge_column(table, "StrcTwst", plaus.STRUCTURAL_TWIST)
    adjust = {col: f.value(key, 1.0) for col, key in _ADJUST.items()}
    for v in adjust.values():
        _judge(v, plaus.ADJUST_FACTOR)
    _judge_column(table, "BMassDen", plaus.POSITIVE_MASS_DENSITY, factor=adjust["BMassDen"])
    _judge_column(table, "FlpStff", plaus.POSITIVE_STIFFNESS, factor=adjust["FlpStff"])
    _judge_column(table, "EdgStff", plaus.POSITIVE_STIFFNESS, factor=adjust["EdgStff"])
    # newer ElastoDyn files write BldFlDmp1 for BldFlDmp(1)
    damping = tuple(f.value(_either(f, k, k.replace("(", "").replace(")", "")))
                    for k in ("BldFlDmp(1)", "BldFlDmp(2)", "BldEdDmp(1)"))
    for v in damping:
        _judge(v, plaus.DAMPING_PERCENT)
    shapes = {}
    for key in _MODE_SHAPES:
        coeffs = [f.value(f"{key}({i})") for i in range(2, 7)]
        total = math.fsum(c.value for c in coeffs)
        if abs(total - 1.0) > plaus.MODE_SHAPE_SUM_TOL:
            raise InputError(
                f"{coeffs[0].where}: {key}(2..6) = {', '.join(c.token for c in coeffs)} (lines "
                f"{coeffs[0].line}-{coeffs[-1].line}) sum to {total:.6g}, impossible: expected a sum of 1 within "
                f"{plaus.MODE_SHAPE_SUM_TOL} (ElastoDyn normalises each mode shape to a unit tip deflection)"
            )
        shapes[key] = [c.value for c in coeffs]
    return _ElastoDynBlade(f, table, adjust, damping, shapes)


def read_elastodyn_blade(path: str | os.PathLike) -> StructuralBlade:
    """Read an ElastoDyn blade file into a :class:`StructuralBlade`.

    The adjustment factors ``AdjBlMs``, ``AdjFlSt``, ``AdjEdSt`` are applied and the
    damping is converted from percent to a fraction of critical.

    Args:
        path: the blade file.

    Returns:
        The :class:`StructuralBlade` (SI units).

    Raises:
        InputError: the file is missing or malformed (``NBlInpSt`` not matching the table,
            a field given twice), or a value is impossible (``BlFract`` not running 0 to 1,
            a non-positive mass or stiffness, damping outside 0..100 %, mode-shape
            coefficients not summing to 1 within ElastoDyn's 0.0015, a stiffness per unit
            mass below 1 m^2/s^2). The message names file, line, field and value as
            written. The bounds that scale with the blade's chord are checked by
            :func:`load_openfast`, which has the AeroDyn blade.

    Warns:
        PlausibilityWarning: damping above 20 %, adjustment factors outside 0.5..2,
            ``|StrcTwst|`` > 45 deg.
    """
    blade = _read_elastodyn_blade(FastFile.read(path))
    blade.check_stiffness_per_mass(None)
    return blade.structural_blade()


# --- the deck ------------------------------------------------------------------------------------

def _either(f: FastFile, *labels: str) -> str:
    """The first of ``labels`` that ``f`` has (a field renamed between format versions)."""
    return next((k for k in labels if f.has(k)), labels[0])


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

    Every value read is checked against the rules of the OpenFAST module that reads it
    and against the physical bounds of :mod:`jaxrotor.turbine.plausibility`, in the deck's
    terms: messages name the file, the line, the deck field and the value as written.

    Args:
        fst: the ``.fst`` main file.
        elastodyn: the ElastoDyn main file (overrides the one the ``.fst`` names;
            required without ``fst``).
        aerodyn: the AeroDyn main file (overrides the one the ``.fst`` names; required
            without ``fst``).
        servodyn: the ServoDyn file (overrides the one the ``.fst`` names; optional).
        name: the turbine's name (default: the ``.fst`` or ElastoDyn file name).
        polar_smoothing: ``"linear"`` (default) interpolates the polar tables linearly, as
            AeroDyn does; ``"ccblade"`` first smooths them with CCBlade's splines
            (:func:`~jaxrotor.turbine.spline_smoothed`), for like-for-like
            comparisons with CCBlade.

    Returns:
        The :class:`Turbine` (SI units, angles in rad).

    Raises:
        InputError: a file is missing (named with the field and line that refer to it),
            malformed, or has an impossible value; ``polar_smoothing`` is not one of
            ``"linear"``, ``"ccblade"``.

    Warns:
        PlausibilityWarning: a value that is possible but unusual for a wind turbine.
    """
    one_of("load_openfast.polar_smoothing", polar_smoothing, ("linear", "ccblade"))
    main = None
    if fst is not None:
        main = FastFile.read(fst)
        main.check_unique()
        name = name or main.path.stem
    elif elastodyn is None or aerodyn is None:
        raise InputError("load_openfast: need an .fst file or both elastodyn= and aerodyn= files")

    ed = FastFile.read(elastodyn) if elastodyn is not None else main.open("EDFile")
    ad = FastFile.read(aerodyn) if aerodyn is not None else main.open("AeroFile")
    sd = None
    if servodyn is not None:
        sd = FastFile.read(servodyn)
    elif main is not None and main.has("ServoFile") and not (main.has("CompServo") and main.integer("CompServo") == 0):
        sd = main.open("ServoFile")
    for f in (ed, ad, sd):
        if f is not None:
            f.check_unique()

    # --- rotor and drivetrain (ElastoDyn) ----------------------------------------------
    n_blades = ed.integer("NumBl")
    blades = ed.value("NumBl")
    _require(blades, n_blades >= 1, "NumBl >= 1")
    if n_blades > 3:
        _warn(f"{blades.where}: NumBl = {blades.token} is unusual: expected 1 <= NumBl <= 3 (what ElastoDyn models)")
    tip, hub = ed.value("TipRad"), ed.value("HubRad")
    _judge(tip, plaus.positive("m"))
    _judge(hub, plaus.nonnegative("m", "ElastoDyn requires HubRad >= 0"))
    _require(hub, hub.value < tip.value, f"HubRad < TipRad = {tip.token} m (line {tip.line})", "m")
    _judge(hub, plaus.Bounds("m", warn_hi=plaus.HUB_RADIUS_FRACTION_MAX * tip.value, warn_basis=(
        f"{plaus.HUB_RADIUS_FRACTION_MAX} x TipRad; real hubs end at 2-15 % of the tip radius")))
    _judge(ed.value("PreCone(1)"), plaus.PRECONE)
    _judge(ed.value("ShftTilt"), plaus.SHAFT_TILT)
    for label in ("HubMass", "HubIner", "GenIner"):
        _judge(ed.value(label, 0.0 if label == "HubMass" else None),
               plaus.nonnegative("kg" if label == "HubMass" else "kg m^2"))
    _judge(ed.value("GBRatio"), plaus.GEARBOX_RATIO)
    _judge(ed.value("GBoxEff", 100.0), plaus.EFFICIENCY_PERCENT)
    _judge(ed.value("DTTorSpr"), plaus.positive("N m/rad", "a drivetrain stiffness"))
    _judge(ed.value("DTTorDmp"), plaus.nonnegative("N m/(rad/s)"))

    tilt = np.radians(ed.number("ShftTilt"))
    hub_height = ed.number("TowerHt") + ed.number("Twr2Shft") + ed.number("OverHang") * np.sin(tilt)
    height_fields = [ed.value(k) for k in ("TowerHt", "Twr2Shft", "OverHang", "ShftTilt")]
    height_text = ("TowerHt + Twr2Shft + OverHang x sin(ShftTilt) = {} + {} + {} x sin({} deg) (lines {}-{}) = "
                   .format(*(v.token for v in height_fields), min(v.line for v in height_fields),
                           max(v.line for v in height_fields)) + f"{hub_height:.6g} m")
    rotor_kw = dict(
        n_blades=n_blades,
        hub_radius=ed.number("HubRad"),
        tip_radius=ed.number("TipRad"),
        precone=np.radians(ed.number("PreCone(1)")),
        shaft_tilt=tilt,
        hub_height=hub_height,
        hub_mass=ed.number("HubMass", 0.0),
        hub_inertia=ed.number("HubIner"),
        overhang=ed.number("OverHang"),
    )
    drivetrain_kw = dict(
        gearbox_ratio=ed.number("GBRatio"),
        gearbox_efficiency=ed.number("GBoxEff", 100.0) / 100.0,
        generator_inertia=ed.number("GenIner"),
        torsional_stiffness=ed.number("DTTorSpr"),
        torsional_damping=ed.number("DTTorDmp"),
    )
    ed_blade = _read_elastodyn_blade(ed.open(_either(ed, "BldFile(1)", "BldFile1")))

    # --- airfoils: AeroDyn's main file lists them; the blade file refers to them by id ----
    n_af = ad.integer("NumAFfiles")
    count = ad.value("NumAFfiles")
    _require(count, n_af >= 1, "NumAFfiles >= 1 (AeroDyn)")
    entries = ad.list_entries("AFNames", len(ad.lines))  # all that are listed
    if len(entries) != n_af:
        only = "only " if len(entries) < n_af else ""
        raise InputError(
            f"{count.where}: NumAFfiles = {count.token} but {only}{len(entries)} airfoil file names are listed "
            f"(lines {entries[0][1]}-{entries[-1][1]})"
        )
    incol = tuple(ad.value(k, d) for k, d in zip(_INCOL_FIELDS, (1, 2, 3, 0)))
    for k, v in enumerate(incol):
        lowest = 0 if k == 3 else 1
        _require(v, v.value == int(v.value) and v.value >= lowest,
                 f"an integer >= {lowest} (the column of {_POLAR_FIELDS[k]} in the polar tables)")
    columns = tuple(int(v.value) for v in incol)
    airfoils = []
    for token, line in entries:
        path = ad.path.parent / token.strip('"')
        if not path.is_file():
            raise InputError(f"{ad.path}:{line}: AFNames entry \"{token}\": file not found ({path})")
        airfoils.append(_read_polar(FastFile.read(path), columns, incol))
    if polar_smoothing == "ccblade":
        airfoils = [spline_smoothed(af) for af in airfoils]

    # --- AeroDyn blade, and the checks that need both files ------------------------------
    blade_file = ad.open(_either(ad, "ADBlFile(1)", "ADBlFile1"))
    nodes, table = _read_aerodyn_blade(blade_file)
    ids = nodes["airfoil_id"]
    for i in range(len(ids)):
        _require(table.cell("BlAFID", i), ids[i] <= n_af,
                 f"BlAFID <= NumAFfiles = {count.token} ({count.where})")
    length = tip.value - hub.value
    last = table.cell("BlSpn", len(ids) - 1)
    end = hub.value + last.value
    gap = tip.value - end
    reaches = (f"the AeroDyn blade ends at HubRad + {last.field} = {hub.token} + {last.token} = {end:.6g} m "
               f"({last.where})")
    if gap < -plaus.TIP_OVERSHOOT_TOL:
        raise InputError(f"{tip.where}: TipRad = {tip.token} m is impossible: {reaches}, beyond the tip; expected "
                         f"HubRad + BlSpn(last) = TipRad")
    for limit, kind in ((plaus.TIP_GAP_IMPOSSIBLE, "impossible"), (plaus.TIP_GAP_UNUSUAL, "unusual")):
        if gap > limit * length:
            message = (f"{tip.where}: TipRad = {tip.token} m is {kind}: {reaches}, {gap:.4g} m short of the tip; "
                       f"expected a gap <= {limit:.1%} of the blade length (is NumBlNds one short?)")
            if kind == "impossible":
                raise InputError(message)
            _warn(message)
            break
    tower = ed.value("TowerHt")
    if not hub_height > tip.value:
        raise InputError(f"{tower.where}: the hub height {height_text} is impossible: expected a hub height above "
                         f"TipRad = {tip.token} m (line {tip.line}); ElastoDyn: the blade tip would strike the ground")
    _judge_column(table, "BlChord", plaus.chord(length))
    _judge_column(table, "BlChord", plaus.chord_solidity(n_blades, tip.value))
    max_chord = float(np.max(nodes["chord"]))
    _judge_column(ed_blade.table, "BMassDen", plaus.mass_density(max_chord), factor=ed_blade.adjust["BMassDen"])
    for col in ("FlpStff", "EdgStff"):
        _judge_column(ed_blade.table, col, plaus.bending_stiffness(max_chord), factor=ed_blade.adjust[col])
    ed_blade.check_stiffness_per_mass(max_chord)

    # hub and drivetrain against the rotor they carry (the blades' mass and inertia)
    x = ed_blade.table.column("BlFract") * length
    mass = ed_blade.table.column("BMassDen") * ed_blade.adjust["BMassDen"].value

    def integral(y):  # trapezoidal rule over the stations
        return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x)))

    blades_mass = n_blades * integral(mass)
    blades_inertia = n_blades * integral(mass * (hub.value + x) ** 2)
    hub_inertia, gen_inertia = ed.value("HubIner"), ed.value("GenIner")
    _judge(ed.value("HubMass", 0.0), plaus.hub_mass(blades_mass))
    _judge(hub_inertia, plaus.hub_inertia(blades_inertia))
    _judge(gen_inertia, plaus.generator_inertia(blades_inertia, ed.number("GBRatio")))
    if hub_height > plaus.HUB_HEIGHT_UNUSUAL:
        _warn(f"{tower.where}: the hub height {height_text} is unusual: expected a hub height <= "
              f"{plaus.HUB_HEIGHT_UNUSUAL:g} m (the tallest hub heights built are below 200 m)")
    if not ed.has("DrTrDOF") or ed.flag("DrTrDOF"):
        # the drivetrain's torsional mode, rotor against generator (ElastoDyn's DrTrDOF)
        spring, damper = ed.value("DTTorSpr"), ed.value("DTTorDmp")
        j_rotor = blades_inertia + hub_inertia.value
        j_gen = gen_inertia.value * ed.number("GBRatio") * ed.number("GBRatio")
        if 0.0 < j_gen < math.inf:  # (an absurd GBRatio has been warned about already)
            j_eq = j_rotor * j_gen / (j_rotor + j_gen)
            frequency = math.sqrt(spring.value / j_eq) / (2.0 * math.pi)
            _judge(DeckValue(spring.file, spring.line, "DTTorSpr", f"{spring.token} N m/rad, a torsional "
                             f"frequency of {frequency:.4g}", frequency, "frequency"), plaus.drivetrain_frequency())
            zeta = damper.value / (2.0 * math.sqrt(spring.value * j_eq))
            _judge(DeckValue(damper.file, damper.line, "DTTorDmp", f"{damper.token} N m/(rad/s), a damping ratio "
                             f"of {zeta:.4g}", zeta, "damping ratio"), plaus.drivetrain_damping_ratio())

    # --- generator torque law (ServoDyn) ------------------------------------------------
    controller_kw = None
    if sd is not None:
        gain, speed, torque = sd.value("VS_Rgn2K"), sd.value("VS_RtGnSp"), sd.value("VS_RtTq")
        simple = not sd.has("VSContrl") or sd.number("VSContrl") == 1
        try:
            _judge(gain, plaus.nonnegative("N m/rpm^2"))
            _judge(speed, plaus.rated_generator_speed(tip.value, ed.number("GBRatio")))
            _judge(torque, plaus.nonnegative("N m"))
            _judge(sd.value("VS_SlPc"), plaus.SLIP_PERCENT)
        except InputError as err:
            if simple:
                raise
            # a controller DLL (VSContrl = 5) leaves the VS_* fields unused, often 9999.9
            mode = sd.value("VSContrl")
            raise InputError(f"{err}; note VSContrl = {mode.token} (line {mode.line}): OpenFAST does not use the "
                             f"VS_* fields then, but jaxrotor takes its torque law from them") from None
        _judge(sd.value("GenEff"), plaus.EFFICIENCY_PERCENT)
        if sd.has("VSContrl") and sd.number("VSContrl") == 1:
            region2 = gain.value * speed.value * speed.value  # not speed**2: that raises OverflowError
            _require(gain, region2 <= torque.value,
                     f"VS_Rgn2K x VS_RtGnSp^2 <= VS_RtTq = {torque.token} N m (line {torque.line}; ServoDyn), got "
                     f"{region2:.6g} N m with VS_RtGnSp = {speed.token} rpm", "N m/rpm^2")
        rpm = np.pi / 30.0
        controller_kw = dict(
            region2_gain=sd.number("VS_Rgn2K") / rpm**2,
            rated_generator_speed=sd.number("VS_RtGnSp") * rpm,
            rated_generator_torque=sd.number("VS_RtTq"),
            slip=sd.number("VS_SlPc") / 100.0,
            generator_efficiency=sd.number("GenEff") / 100.0,
        )

    # --- environment (.fst, else AeroDyn) -----------------------------------------------
    env_file = main if main is not None else ad
    density = env_file.value("AirDens", 1.225)
    viscosity = env_file.value("KinVisc", 1.4639e-5)
    _judge(density, plaus.AIR_DENSITY)
    _judge(viscosity, plaus.KINEMATIC_VISCOSITY)
    sound = env_file.value("SpdSound", 340.3)
    _judge(sound, plaus.SPEED_OF_SOUND)
    env_kw = {"air_density": density.value, "kinematic_viscosity": viscosity.value, "speed_of_sound": sound.value}
    if main is not None:
        gravity = main.value("Gravity", 9.80665)
        _judge(gravity, plaus.GRAVITY if gravity.value != 0.0 else plaus.nonnegative("m/s^2"))
        env_kw["gravity"] = gravity.value
    if sd is not None:
        _judge(torque, plaus.rated_generator_torque(tip.value, density.value, speed.value))

    # --- the model (its own checks should find nothing left to reject) ------------------
    def build(file: FastFile, make, **kw):
        try:
            return make(**kw)
        except InputError as err:
            raise InputError(f"{file.path}: {err}") from None

    rotor = build(ed, Rotor, **rotor_kw)
    drivetrain = build(ed, Drivetrain, **drivetrain_kw)
    structural_blade = ed_blade.structural_blade()
    polars = build(blade_file, PolarTable.from_airfoils, airfoils=airfoils, index=(ids - 1).astype(int))
    aero_blade = build(blade_file, AeroBlade, radius=rotor.hub_radius + nodes["span"], chord=nodes["chord"],
                       twist=np.radians(nodes["twist_deg"]), polars=polars)
    controller = build(sd, TorqueController, **controller_kw) if sd is not None else None
    return Turbine(
        name=name or ed.path.stem,
        rotor=rotor,
        aero_blade=aero_blade,
        structural_blade=structural_blade,
        drivetrain=drivetrain,
        controller=controller,
        environment=build(env_file, Environment, **env_kw),
    )
