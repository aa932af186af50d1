"""Input validation shared by the data model.

Checks run when a pytree is built from concrete values (load time, in Python). Values that
are tracers (a Module rebuilt inside ``jit``/``vmap``/``grad``) cannot be inspected and
are skipped: the functions that consume them guard what can only be known there with
``equinox.error_if``.
"""

from __future__ import annotations

import jax
import numpy as np

from .errors import InputError  # noqa: F401  (re-exported: the checks raise it)


def is_concrete(x) -> bool:
    """True when ``x`` holds actual numbers (not a JAX tracer).

    Args:
        x: any pytree.

    Returns:
        ``True`` when no leaf of ``x`` is a ``jax.core.Tracer``.
    """
    return not any(isinstance(leaf, jax.core.Tracer) for leaf in jax.tree_util.tree_leaves(x))


def first_non_finite(tree) -> tuple[str, float] | None:
    """The first non-finite entry among the concrete float arrays of a pytree.

    Args:
        tree: any pytree; tracers and non-float leaves are skipped.

    Returns:
        ``(path, value)``: the path in ``jax.tree_util.keystr`` form with the index
        (e.g. ``.pitch.pitch[0]``) and the value; ``None`` when every entry is finite.
    """
    leaves, _ = jax.tree_util.tree_flatten_with_path(tree)
    for path, leaf in leaves:
        if isinstance(leaf, jax.core.Tracer) or not hasattr(leaf, "dtype"):
            continue
        if not np.issubdtype(np.asarray(leaf).dtype, np.floating):
            continue
        v = np.asarray(leaf)
        bad = ~np.isfinite(v)
        if bad.any():
            i = np.unravel_index(int(np.flatnonzero(bad)[0]), v.shape) if v.ndim else ()
            index = "[" + ", ".join(str(k) for k in i) + "]" if i else ""
            return jax.tree_util.keystr(path) + index, float(v[i] if i else v)
    return None


def _values(owner: str, name: str, x) -> np.ndarray | None:
    """``x`` as floats (None for a tracer, which is not checked).

    Raises:
        InputError: ``x`` is not numbers (a string, None, ...), naming ``owner.name``.
    """
    if not is_concrete(x):
        return None
    try:
        return np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{owner}.{name}: must be a number, got {x!r}") from None


def _fmt(x) -> str:
    """A number as a user wrote it: ``nan``, ``-0.5``, ``1e+300`` (not ``np.float64(...)``)."""
    return repr(float(x))


def _first_bad(mask: np.ndarray) -> int:
    return int(np.flatnonzero(np.ravel(mask))[0])


def finite(owner: str, name: str, x) -> None:
    """Every entry of ``x`` is finite (no NaN or inf).

    Args:
        owner: the class or function the value belongs to, for the message.
        name: the field name, for the message.
        x: the value (a tracer is not checked).

    Raises:
        InputError: ``"{owner}.{name}: must be finite, got ... at index i"``.
    """
    v = _values(owner, name, x)
    if v is None:
        return
    bad = ~np.isfinite(v)
    if bad.any():
        i = _first_bad(bad)
        raise InputError(f"{owner}.{name}: must be finite, got {_fmt(np.ravel(v)[i])} at index {i}")


def positive(owner: str, name: str, x) -> None:
    """Every entry of ``x`` is finite and $> 0$.

    Args:
        owner: the class or function the value belongs to, for the message.
        name: the field name, for the message.
        x: the value (a tracer is not checked).

    Raises:
        InputError: an entry is not finite or not positive.
    """
    finite(owner, name, x)
    v = _values(owner, name, x)
    if v is None:
        return
    bad = ~(v > 0)
    if bad.any():
        i = _first_bad(bad)
        raise InputError(f"{owner}.{name}: must be > 0, got {_fmt(np.ravel(v)[i])} at index {i}")


def nonnegative(owner: str, name: str, x) -> None:
    r"""Every entry of ``x`` is finite and $\geq 0$.

    Args:
        owner: the class or function the value belongs to, for the message.
        name: the field name, for the message.
        x: the value (a tracer is not checked).

    Raises:
        InputError: an entry is not finite or negative.
    """
    finite(owner, name, x)
    v = _values(owner, name, x)
    if v is None:
        return
    bad = ~(v >= 0)
    if bad.any():
        i = _first_bad(bad)
        raise InputError(f"{owner}.{name}: must be >= 0, got {_fmt(np.ravel(v)[i])} at index {i}")


def in_range(owner: str, name: str, x, lo: float, hi: float) -> None:
    """Every entry of ``x`` is finite and lies in the closed interval $[lo, hi]$.

    Args:
        owner: the class or function the value belongs to, for the message.
        name: the field name, for the message.
        x: the value (a tracer is not checked).
        lo: the lower bound (included).
        hi: the upper bound (included).

    Raises:
        InputError: an entry is not finite or outside $[lo, hi]$.
    """
    finite(owner, name, x)
    v = _values(owner, name, x)
    if v is None:
        return
    bad = (v < lo) | (v > hi)
    if bad.any():
        i = _first_bad(bad)
        raise InputError(
            f"{owner}.{name}: must lie in [{lo}, {hi}], got {_fmt(np.ravel(v)[i])} at index {i}"
        )


def increasing(owner: str, name: str, x) -> None:
    """``x`` is finite, one-dimensional and strictly increasing.

    Args:
        owner: the class or function the value belongs to, for the message.
        name: the field name, for the message.
        x: the value (a tracer is not checked).

    Raises:
        InputError: ``x`` is not finite, not one-dimensional or not strictly increasing
            (the message names the first two offending entries).
    """
    finite(owner, name, x)
    v = _values(owner, name, x)
    if v is None:
        return
    if v.ndim != 1:
        raise InputError(f"{owner}.{name}: must be one-dimensional, got shape {v.shape}")
    d = np.diff(v)
    if (d <= 0).any():
        i = _first_bad(d <= 0)
        raise InputError(
            f"{owner}.{name}: must be strictly increasing, got {_fmt(v[i])} then {_fmt(v[i + 1])} "
            f"at indices {i}, {i + 1}"
        )


def one_of(name: str, value, choices) -> None:
    """``value`` is one of ``choices``.

    Args:
        name: the field as the user wrote it (``"Case.inflow_model"``, ``"--model"``).
        value: the value given.
        choices: the allowed values, in the order the message lists them.

    Raises:
        InputError: ``"{name}: must be one of 'a', 'b', got 'x'"``.
    """
    if value not in choices:
        raise InputError(f"{name}: must be one of {', '.join(repr(c) for c in choices)}, got {value!r}")


def same_shape(owner: str, **arrays) -> None:
    """All named arrays have the same shape.

    Args:
        owner: the class or function the arrays belong to, for the message.
        **arrays: the arrays by field name.

    Raises:
        InputError: the shapes differ (the message lists each name with its shape).
    """
    shapes = {k: np.shape(v) for k, v in arrays.items()}
    if len(set(shapes.values())) > 1:
        desc = ", ".join(f"{k} {s}" for k, s in shapes.items())
        raise InputError(f"{owner}: arrays must have matching lengths, got {desc}")


def fortran_number(token: str) -> float | None:
    """The number a text token spells, Fortran ``D`` exponents too (``1.5D-3``), or None
    (the input files of OpenFAST and ROSCO are read by Fortran)."""
    try:
        return float(token.replace("D", "E").replace("d", "e"))
    except ValueError:
        return None
