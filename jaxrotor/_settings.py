"""One declaration per user-facing setting.

A :class:`Setting` declares a setting once: its canonical name (the Python field, the TOML
key and the dataset attribute), its type, unit, valid range or choices, default, help text,
and the older names users may still type (CLI flag aliases, TOML key aliases). From that
one declaration come

* the ``argparse`` flag(s) of every command that has the setting
  (:func:`add_argument`), whose value remembers which option string the user typed;
* the strict TOML reading (:func:`toml_value`): a TOML boolean for a switch (the string
  ``"false"`` is an error, not True), a number for a number, an array of the right length
  for a tuple, unknown keys rejected by name;
* the validation (:meth:`Setting.check`), whose messages name what the user typed: the
  flag (``--tmax``), the file, line and key (``case.toml:4: [switches] gravity``) or the
  Python field (``Case.t_final``);
* the documentation table (:func:`markdown_table`).

The values at this edge are in the units people quote (m/s, deg, rpm, s) and counts are
1-based where they number things (blades, elements, nodes); the physics API below is SI,
radians and 0-based.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import re
from collections.abc import Sequence
from typing import Any

from .errors import InputError

_MISSING = object()


@dataclasses.dataclass(frozen=True)
class Setting:
    """A user-facing setting, declared once (see the module docstring for what derives
    from it).

    Attributes:
        name: canonical name: Python field, TOML key, dataset attribute.
        type: ``float``, ``int``, ``bool``, ``str``, ``tuple`` (of floats, ``length`` of
            them) or ``list`` (a grid of floats: ``start:stop:count`` or a comma list on the
            command line; each value within the bounds).
        help: one sentence, no unit (the unit is its own column).
        unit: SI-style unit symbol, or "" for dimensionless.
        default: the default value (``None``: unset, optional).
        minimum: the lower bound, closed unless ``exclusive_minimum`` (None: unbounded).
        maximum: the upper bound, closed unless ``exclusive_maximum`` (None: unbounded).
        exclusive_minimum: ``True`` makes ``minimum`` an open bound.
        exclusive_maximum: ``True`` makes ``maximum`` an open bound.
        choices: the allowed values of a ``str`` setting.
        length: number of values of a ``tuple`` setting.
        flag: CLI flag (default ``--name-with-dashes``; "" for no flag).
        flag_aliases: older flags that still work (e.g. ``--tmax`` for ``--t-final``).
        key: TOML key (default ``name``; "" for no TOML key).
        key_aliases: older TOML keys, ``"table.key"`` for a key inside a table.
        metavar: the placeholder in the help (e.g. ``T:BEFORE:AFTER``).
        table: the TOML table the key may also be written in (e.g. ``"switches"``).
        existing_file: a ``str`` setting naming a file that must exist.
    """

    name: str
    type: type
    help: str
    unit: str = ""
    default: Any = None
    minimum: float | None = None
    maximum: float | None = None
    exclusive_minimum: bool = False
    exclusive_maximum: bool = False
    choices: tuple = ()
    length: int | None = None
    flag: str | None = None
    flag_aliases: tuple = ()
    key: str | None = None
    key_aliases: tuple = ()
    metavar: str | None = None
    table: str | None = None
    existing_file: bool = False

    @property
    def cli_flag(self) -> str:
        """The canonical CLI flag (may be "" for none)."""
        return "--" + self.name.replace("_", "-") if self.flag is None else self.flag

    @property
    def toml_key(self) -> str:
        """The canonical TOML key (may be "" for none)."""
        return self.name if self.key is None else self.key

    def with_(self, **changes) -> Setting:
        """This declaration with some attributes changed (a command's own default or range).

        Args:
            **changes: the attributes to replace, by name.

        Returns:
            A new :class:`Setting`.
        """
        return dataclasses.replace(self, **changes)

    # -- validation -----------------------------------------------------------------
    def range_text(self) -> str:
        """The valid values, in words (for messages and the documentation)."""
        if self.choices:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.type is bool:
            return "true or false"
        if self.type is str:
            return "an existing file" if self.existing_file else "text"
        lo, hi = self.minimum, self.maximum
        num = (lambda x: str(int(x))) if self.type is int else (lambda x: f"{x:g}")  # noqa: E731
        what = {tuple: f"{self.length} numbers", list: "numbers"}.get(self.type, "")
        if lo is None and hi is None:
            return what or "any finite number"
        if hi is None:
            text = f"{'>' if self.exclusive_minimum else '>='} {num(lo)}"
        elif lo is None:
            text = f"{'<' if self.exclusive_maximum else '<='} {num(hi)}"
        else:
            left, right = "(" if self.exclusive_minimum else "[", ")" if self.exclusive_maximum else "]"
            text = f"in {left}{num(lo)}, {num(hi)}{right}"
        return f"{what}, each {text}" if what else text

    def _fail(self, source: str, what: str, value) -> InputError:
        unit = f" {self.unit}" if self.unit and isinstance(value, (int, float)) else ""
        return InputError(f"{source}: {what}, got {_show(value)}{unit}")

    def _check_number(self, v, source):
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise self._fail(source, "must be a number", v)
        if self.type is int and not float(v).is_integer():
            raise self._fail(source, "must be an integer", v)
        if not math.isfinite(v):
            raise self._fail(source, "must be finite", v)
        lo, hi = self.minimum, self.maximum
        if (lo is not None and (v <= lo if self.exclusive_minimum else v < lo)) or (
                hi is not None and (v >= hi if self.exclusive_maximum else v > hi)):
            unit = f" {self.unit}" if self.unit else ""
            bounds = self.with_(type=float).range_text() if self.type is list else self.range_text()
            what = "each value must be" if self.type is list else "must be"
            raise InputError(f"{source}: {what} {bounds}{unit}, got {_show(float(v))}{unit}")
        return int(v) if self.type is int else float(v)

    def check(self, value, source: str):
        """Check a value against this declaration.

        ``None`` is accepted (unset) where the default is None.

        Args:
            value: the value, already of a Python type (from TOML, the CLI or Python).
            source: what the user typed, for the message (a flag, ``file:line key``, a
                Python field).

        Returns:
            The value in its canonical type (``float``, ``int``, ``tuple`` of floats, ...).

        Raises:
            InputError: the value has the wrong type, is not finite, is outside the bounds
                or choices, or names a missing file; the message starts with ``source``.
        """
        if value is None and self.default is None:
            return None
        if self.type is bool:
            if not isinstance(value, bool):
                raise self._fail(source, "must be true or false", value)
            return value
        if self.type is str:
            if not isinstance(value, str):
                raise self._fail(source, "must be a string", value)
            if self.choices and value not in self.choices:
                raise self._fail(source, f"must be {self.range_text()}", value)
            if self.existing_file and not os.path.isfile(value):
                raise InputError(f"{source}: file not found: {value}")
            return value
        if self.type is tuple:
            if not isinstance(value, (list, tuple)) or len(value) != self.length:
                raise self._fail(source, f"must be {self.length} numbers", value)
            return tuple(float(self._check_number(x, source)) for x in value)
        if self.type is list:
            if not isinstance(value, (list, tuple)) or not 1 <= len(value) <= 100_000:
                raise self._fail(source, "must be 1 to 100000 numbers", value)
            return [float(self._check_number(x, source)) for x in value]
        return self._check_number(value, source)

    def parse_text(self, text: str, source: str):
        """Convert a CLI string to this setting's type and check it.

        Args:
            text: the string typed after the flag.
            source: the flag typed, for the message.

        Returns:
            The checked value (see :meth:`check`).

        Raises:
            InputError: the text does not parse or the value fails :meth:`check`.
        """
        if self.type is bool:
            raise AssertionError("boolean flags take no value")
        if self.type is str:
            return self.check(text, source)
        if self.type is list:
            return self.check(_grid(text, source), source)
        if self.type is tuple:
            parts = text.split(":")
            try:
                values = [float(x) for x in parts]
            except ValueError:
                raise InputError(f"{source}: must be {self.length} numbers separated by ':'"
                                 f"{f' ({self.metavar})' if self.metavar else ''}, got {text!r}") from None
            if len(values) != self.length:
                raise InputError(f"{source}: must be {self.length} numbers separated by ':'"
                                 f"{f' ({self.metavar})' if self.metavar else ''}, got {text!r}")
            return self.check(values, source)
        try:
            number = float(text) if self.type is float else int(text)
        except ValueError:
            kind = "an integer" if self.type is int else "a number"
            raise InputError(f"{source}: must be {kind}, got {text!r}") from None
        return self.check(number, source)


def _grid(text: str, source: str) -> list[float]:
    """``start:stop:count`` (count >= 1, evenly spaced, both ends included) or a comma list."""
    try:
        if ":" in text:
            a, b, n = text.split(":")
            start, stop, count = float(a), float(b), int(n)
        else:
            return [float(x) for x in text.split(",")]
    except ValueError:
        raise InputError(f"{source}: must be start:stop:count or a comma list of numbers, got {text!r}") from None
    if count < 1:
        raise InputError(f"{source}: the count of start:stop:count must be >= 1, got {text!r}")
    if count == 1:
        return [start]
    return [start + (stop - start) * i / (count - 1) for i in range(count)]


def _show(value) -> str:
    """A value as the user would have written it: ``200`` (not ``200.0``), ``1e+300``,
    ``nan``, ``the string 'false'``."""
    if isinstance(value, str):
        return f"the string {value!r}"
    if isinstance(value, float):
        text = repr(value)
        return text[:-2] if text.endswith(".0") else text
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_show(v) for v in value) + "]"
    return repr(value)


# -- argparse -----------------------------------------------------------------------------
class _Store(argparse.Action):
    """Stores ``(value, option string typed)`` so that messages can name the flag used."""

    def __init__(self, option_strings, dest, setting: Setting, const=_MISSING, **kw):
        self.setting = setting
        self._const = const
        super().__init__(option_strings, dest, nargs=0 if const is not _MISSING else None, **kw)

    def __call__(self, parser, namespace, values, option_string=None):
        if self._const is not _MISSING:
            value = self._const
        else:
            value = self.setting.parse_text(values, option_string)
        setattr(namespace, self.dest, (value, option_string))


class _Append(_Store):
    def __call__(self, parser, namespace, values, option_string=None):
        value = self.setting.parse_text(values, f"{option_string} {values}")
        items = list(getattr(namespace, self.dest, None) or [])
        items.append((value, f"{option_string} {values}"))
        setattr(namespace, self.dest, items)


def add_argument(parser: argparse.ArgumentParser, setting: Setting, *, repeatable: bool = False) -> None:
    """Add a setting's flag(s) to a parser.

    ``--flag VALUE`` (and its aliases); for a switch ``--flag`` / ``--no-flag`` (a
    default-on switch's old ``--no-...`` aliases too). The parsed attribute
    (``setting.name``) is ``(value, option string)`` or None if not given.

    Args:
        parser: the command's parser.
        setting: the declaration.
        repeatable: ``True`` to collect a list of ``(value, option string)``, one per
            occurrence of the flag.
    """
    if not setting.cli_flag:
        return
    hidden = setting.default is None or setting.default is False or setting.default == () or repeatable
    default_text = "" if hidden else f" (default {_doc_value(setting)})"
    unit = f", {setting.unit}" if setting.unit else ""
    if setting.type is bool:
        on = list(dict.fromkeys([setting.cli_flag] + [a for a in setting.flag_aliases if not a.startswith("--no-")]))
        off = list(dict.fromkeys(["--no-" + setting.cli_flag[2:]]
                                 + [a for a in setting.flag_aliases if a.startswith("--no-")]))
        parser.add_argument(*on, dest=setting.name, action=_Store, setting=setting, const=True, default=None,
                            help=_escape(f"{setting.help}{' (default)' if setting.default else ''}"))
        parser.add_argument(*off, dest=setting.name, action=_Store, setting=setting, const=False, default=None,
                            help=f"{'without it (default)' if setting.default is False else 'switch it off'}")
        return
    metavar = setting.metavar or ("{" + ",".join(setting.choices) + "}" if setting.choices else setting.name.upper())
    parser.add_argument(setting.cli_flag, *setting.flag_aliases, dest=setting.name,
                        action=_Append if repeatable else _Store, setting=setting, default=None, metavar=metavar,
                        help=_escape(f"{setting.help}{unit}{default_text}"
                                     + (f"; {setting.range_text()}" if setting.minimum is not None
                                        or setting.maximum is not None else "")
                                     + ("; repeatable" if repeatable else "")))


def _escape(text: str) -> str:
    return text.replace("%", "%%")  # argparse formats help strings with %


def given(args: argparse.Namespace, name: str):
    """A setting as given on the command line.

    Args:
        args: the parsed arguments.
        name: the setting's name.

    Returns:
        ``(value, flag typed)``, or None if the flag was not given.
    """
    return getattr(args, name, None)


def value(args: argparse.Namespace, setting: Setting):
    """The value of a setting on the command line, or its default.

    Args:
        args: the parsed arguments.
        setting: the declaration.

    Returns:
        The value given, else ``setting.default``.
    """
    got = getattr(args, setting.name, None)
    return setting.default if got is None else got[0]


class OneLineParser(argparse.ArgumentParser):
    """``argparse`` whose errors are one line (``jaxrotor simulate: error: ...``) and exit
    status 2, without the usage block, and whose flag values are checked by their
    :class:`Setting` (an ``InputError`` while parsing becomes such a line)."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")

    def parse_known_args(self, args=None, namespace=None):
        try:
            return super().parse_known_args(args, namespace)
        except InputError as err:  # a flag's value failed its Setting's check
            self.exit(2, f"{self.prog}: error: {err}\n")


# -- TOML ------------------------------------------------------------------------------------
def key_line(text: str, key: str, table: str | None = None) -> int | None:
    """The line of a key in a TOML text.

    ``tomllib`` reports no positions; this is enough to point at the line a user wrote.

    Args:
        text: the TOML text.
        key: the key.
        table: the table the key is in (``None``: top level).

    Returns:
        The 1-based line of ``key = ...`` (inside ``[table]`` if given), or None.
    """
    current = None
    pattern = re.compile(rf"^\s*{re.escape(key)}\s*=")
    for n, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        header = re.match(r"^\[\[?\s*([A-Za-z0-9_.\-]+)\s*\]\]?", stripped)
        if header:
            current = header.group(1)
            continue
        if current == table and pattern.match(line):
            return n
    return None


def toml_value(setting: Setting, value, source: str):
    """Check a value read from TOML strictly.

    TOML's types must match: a switch is a TOML boolean, a number a TOML number, a tuple
    an array; arrays become tuples.

    Args:
        setting: the declaration.
        value: the value ``tomllib`` read.
        source: ``file:line key``, for the message.

    Returns:
        The checked value (see :meth:`Setting.check`).

    Raises:
        InputError: the value fails :meth:`Setting.check`.
    """
    if setting.type is tuple and isinstance(value, list):
        value = tuple(value)
    return setting.check(value, source)


# -- documentation ---------------------------------------------------------------------------
def _doc_value(setting: Setting) -> str:
    v = setting.default
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return v
    if isinstance(v, float):
        return f"{v:g}"
    return str(v)


def _toml_name(alias: str) -> str:
    """``"wind.speed"`` -> ``"[wind] speed"``; a top-level key stays as it is."""
    table, _, key = alias.rpartition(".")
    return f"[{table}] {key}" if table else key


def setting(type_: type, help: str, unit: str = "", default=None, **kw) -> dataclasses.Field:
    """A dataclass field declared as a :class:`Setting` named after the field.

    The field of a settings record (e.g. :class:`jaxrotor.system.Case`) is its
    declaration.

    Args:
        type_: the setting's type (see :class:`Setting`).
        help: one sentence, no unit.
        unit: unit symbol, "" for dimensionless.
        default: the default value.
        **kw: the other attributes of :class:`Setting`.

    Returns:
        A ``dataclasses.field`` carrying the declaration in its metadata.
    """
    return dataclasses.field(default=default,
                             metadata={"setting": dict(type=type_, help=help, unit=unit, default=default, **kw)})


def settings_of(cls) -> tuple[Setting, ...]:
    """The declarations of a settings record.

    Args:
        cls: a dataclass whose fields are declared with :func:`setting`.

    Returns:
        The :class:`Setting` of every such field, in field order.
    """
    return tuple(Setting(name=f.name, **f.metadata["setting"]) for f in dataclasses.fields(cls)
                 if "setting" in f.metadata)


def markdown_table(settings: Sequence[Setting], *, toml: bool = True) -> str:
    """The documentation table of some settings, in Markdown.

    Columns: flag (older flags), TOML key (older keys), unit, valid values, default,
    meaning.

    Args:
        settings: the declarations, one row each.
        toml: ``False`` for a command that reads no TOML (no key column).

    Returns:
        The table, one line per row.
    """
    head = ["flag", "TOML key", "unit", "valid", "default", "meaning"] if toml else \
        ["flag", "unit", "valid", "default", "meaning"]
    rows = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for s in settings:
        flags = s.cli_flag
        off = "--no-" + flags[2:] if flags else ""
        if s.type is bool and flags:
            flags = f"{flags} / {off}"
        aliases = [a for a in s.flag_aliases if a != off]
        if aliases:
            flags += " (" + ", ".join(aliases) + ")"
        cells = [f"`{flags or '-'}`"]
        if toml:
            key = s.toml_key or "-"
            if s.table and s.toml_key:
                key = f"{key} or [{s.table}] {s.toml_key}"
            if s.key_aliases:
                key += " (" + ", ".join(_toml_name(a) for a in s.key_aliases) + ")"
            cells.append(f"`{key}`")
        cells += [s.unit or "-", s.range_text(), _doc_value(s), s.help]
        rows.append("| " + " | ".join(cells) + " |")
    return "\n".join(rows)


__all__ = ["OneLineParser", "Setting", "add_argument", "given", "key_line", "markdown_table", "setting", "settings_of",
           "toml_value", "value"]
