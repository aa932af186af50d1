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
    """True when ``x`` holds actual numbers (not a JAX tracer)."""
    return not any(isinstance(leaf, jax.core.Tracer) for leaf in jax.tree_util.tree_leaves(x))


def first_non_finite(tree) -> tuple[str, float] | None:
    """The path (``jax.tree_util.keystr`` form, e.g. ``.pitch.pitch[0]``) and value of the
    first non-finite entry among the concrete float arrays of ``tree``, or None."""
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


def _values(x) -> np.ndarray | None:
    if not is_concrete(x):
        return None
    return np.asarray(x, dtype=float)


def _fmt(x) -> str:
    """A number as a user wrote it: ``nan``, ``-0.5``, ``1e+300`` (not ``np.float64(...)``)."""
    return repr(float(x))


def _first_bad(mask: np.ndarray) -> int:
    return int(np.flatnonzero(np.ravel(mask))[0])


def finite(owner: str, name: str, x) -> None:
    """Every entry of ``x`` is finite (no NaN or inf)."""
    v = _values(x)
    if v is None:
        return
    bad = ~np.isfinite(v)
    if bad.any():
        i = _first_bad(bad)
        raise InputError(f"{owner}.{name}: must be finite, got {_fmt(np.ravel(v)[i])} at index {i}")


def positive(owner: str, name: str, x) -> None:
    """Every entry of ``x`` is finite and > 0."""
    finite(owner, name, x)
    v = _values(x)
    if v is None:
        return
    bad = ~(v > 0)
    if bad.any():
        i = _first_bad(bad)
        raise InputError(f"{owner}.{name}: must be > 0, got {_fmt(np.ravel(v)[i])} at index {i}")


def nonnegative(owner: str, name: str, x) -> None:
    """Every entry of ``x`` is finite and >= 0."""
    finite(owner, name, x)
    v = _values(x)
    if v is None:
        return
    bad = ~(v >= 0)
    if bad.any():
        i = _first_bad(bad)
        raise InputError(f"{owner}.{name}: must be >= 0, got {_fmt(np.ravel(v)[i])} at index {i}")


def in_range(owner: str, name: str, x, lo: float, hi: float) -> None:
    """Every entry of ``x`` lies in the closed interval [lo, hi]."""
    finite(owner, name, x)
    v = _values(x)
    if v is None:
        return
    bad = (v < lo) | (v > hi)
    if bad.any():
        i = _first_bad(bad)
        raise InputError(
            f"{owner}.{name}: must lie in [{lo}, {hi}], got {_fmt(np.ravel(v)[i])} at index {i}"
        )


def increasing(owner: str, name: str, x) -> None:
    """``x`` is one-dimensional and strictly increasing."""
    finite(owner, name, x)
    v = _values(x)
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
    """``value`` is one of ``choices``; ``name`` is what the user wrote (``"Case.inflow_model"``,
    ``"--model"``)."""
    if value not in choices:
        raise InputError(f"{name}: must be one of {', '.join(repr(c) for c in choices)}, got {value!r}")


def same_shape(owner: str, **arrays) -> None:
    """All named arrays have the same shape."""
    shapes = {k: np.shape(v) for k, v in arrays.items()}
    if len(set(shapes.values())) > 1:
        desc = ", ".join(f"{k} {s}" for k, s in shapes.items())
        raise InputError(f"{owner}: arrays must have matching lengths, got {desc}")
