r"""Bracketed scalar root finding, vectorised over independent equations.

:class:`Chandrupatla` is an ``optimistix`` root finder for a function whose $i$-th output
depends only on the $i$-th input (a diagonal Jacobian: e.g. one BEM residual per blade
section). Each component keeps its own bracket and converges on its own; the loop ends
when all have. Being an ``optimistix.AbstractRootFinder``, gradients through the solve
come from ``optimistix.ImplicitAdjoint`` (the implicit function theorem), never from
unrolling the iterations.

Chandrupatla's method is Brent-like (inverse quadratic interpolation where it is safe,
bisection otherwise) with guaranteed convergence inside the bracket, and typically needs
6-10 evaluations to reach machine precision.

??? cite "References"

    - T. R. Chandrupatla, "A new hybrid quadratic/bisection algorithm for finding the zero
      of a nonlinear function without using derivatives", Advances in Engineering
      Software 28 (1997) 145-149.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, ClassVar

import equinox as eqx
import jax.numpy as jnp
import optimistix as optx
from jaxtyping import Array, Bool, Float, PyTree


class _ChandrupatlaState(eqx.Module):
    a: Float[Array, " n"]  # newest point
    b: Float[Array, " n"]  # opposite-sign end of the bracket
    c: Float[Array, " n"]  # previous point
    fa: Float[Array, " n"]
    fb: Float[Array, " n"]
    fc: Float[Array, " n"]
    best: Float[Array, " n"]
    done: Bool[Array, " n"]


def _safe_div(num, den):
    return num / jnp.where(den == 0, 1.0, den)


class Chandrupatla(optx.AbstractRootFinder):
    r"""Chandrupatla's bracketed root finder, componentwise.

    Each component $i$ of ``y`` keeps its own bracket and stops when the bracket is
    shorter than $2\delta_i$, $\delta_i = 2\,\mathrm{rtol}\,|y_i| + \mathrm{atol}$ with
    $y_i$ the bracket end of smaller $|f_i|$ (or, with ``ftol``, when
    $|f_i| \le \mathrm{ftol}$); the solve ends when every component has stopped.

    ``options`` (passed to ``optimistix.root_find``):

    - ``lower``, ``upper`` (required): arrays of the same shape as ``y`` with
      ``fn(lower)`` and ``fn(upper)`` of opposite sign (or zero) in every component.
    - ``f_lower``, ``f_upper`` (optional): those values, if the caller already has them
      (saves two evaluations).
    - ``ftol`` (optional, scalar or per component): also stop where $|f| \le$ ``ftol``
      (a residual at round-off level), which saves the last bracket-closing steps.

    Attributes:
        rtol: relative tolerance on the root.
        atol: absolute tolerance on the root (same units as ``y``).

    ??? cite "References"

        - T. R. Chandrupatla, "A new hybrid quadratic/bisection algorithm for finding the
          zero of a nonlinear function without using derivatives", Advances in
          Engineering Software 28 (1997) 145-149.
    """

    rtol: float = 4.0 * float(jnp.finfo(jnp.float64).eps)
    atol: float = 1e-13
    norm: ClassVar[Callable[[PyTree], Any]] = optx.max_norm

    def init(self, fn, y, args, options, f_struct, aux_struct, tags):
        lower = jnp.broadcast_to(jnp.asarray(options["lower"], f_struct.dtype), y.shape)
        upper = jnp.broadcast_to(jnp.asarray(options["upper"], f_struct.dtype), y.shape)
        if "f_lower" in options:  # the caller has evaluated the bracket ends already
            f_lower = jnp.broadcast_to(jnp.asarray(options["f_lower"], f_struct.dtype), y.shape)
            f_upper = jnp.broadcast_to(jnp.asarray(options["f_upper"], f_struct.dtype), y.shape)
        else:
            f_lower, _ = fn(lower, args)
            f_upper, _ = fn(upper, args)
        exact = (f_lower == 0) | (f_upper == 0)
        best = jnp.where(f_lower == 0, lower, jnp.where(f_upper == 0, upper, 0.5 * (lower + upper)))
        return _ChandrupatlaState(
            a=upper, b=lower, c=upper, fa=f_upper, fb=f_lower, fc=f_upper, best=best, done=exact
        )

    def step(self, fn, y, args, options, state, tags):
        ft, aux = fn(y, args)
        same = jnp.sign(ft) == jnp.sign(state.fa)
        c = jnp.where(same, state.a, state.b)
        fc = jnp.where(same, state.fa, state.fb)
        b = jnp.where(same, state.b, state.a)
        fb = jnp.where(same, state.fb, state.fa)
        a, fa = y, ft

        a_smaller = jnp.abs(fa) < jnp.abs(fb)
        xm = jnp.where(a_smaller, a, b)
        fm = jnp.where(a_smaller, fa, fb)
        tol = 2.0 * self.rtol * jnp.abs(xm) + self.atol
        tlim = _safe_div(tol, jnp.abs(b - c))
        ftol = options.get("ftol", 0.0)
        done = state.done | (jnp.abs(fm) <= ftol) | (tlim > 0.5)

        xi = _safe_div(a - b, c - b)
        ph = _safe_div(fa - fb, fc - fb)
        iqi = (ph**2 < xi) & ((1.0 - ph) ** 2 < 1.0 - xi)
        t_iqi = _safe_div(fa, fb - fa) * _safe_div(fc, fb - fc) + _safe_div(c - a, b - a) * _safe_div(
            fa, fc - fa
        ) * _safe_div(fb, fc - fb)
        t = jnp.where(iqi, t_iqi, 0.5)
        t = jnp.clip(t, tlim, 1.0 - tlim)
        new_y = a + t * (b - a)

        keep = state.done
        new_state = _ChandrupatlaState(
            a=jnp.where(keep, state.a, a),
            b=jnp.where(keep, state.b, b),
            c=jnp.where(keep, state.c, c),
            fa=jnp.where(keep, state.fa, fa),
            fb=jnp.where(keep, state.fb, fb),
            fc=jnp.where(keep, state.fc, fc),
            best=jnp.where(keep, state.best, xm),
            done=done,
        )
        new_y = jnp.where(done, new_state.best, new_y)
        return new_y, new_state, aux

    def terminate(self, fn, y, args, options, state, tags):
        return jnp.all(state.done), optx.RESULTS.successful

    def postprocess(self, fn, y, aux, args, options, state, tags, result):
        return state.best, aux, {}


def first_point(lower: Float[Array, " n"], upper: Float[Array, " n"]) -> Float[Array, " n"]:
    r"""The first point :class:`Chandrupatla` evaluates: the bracket midpoint.

    Pass it as ``y0`` to ``optimistix.root_find``.

    Args:
        lower: lower bracket ends, shape (n,).
        upper: upper bracket ends, shape (n,).

    Returns:
        $(\mathrm{lower} + \mathrm{upper})/2$, shape (n,).
    """
    return 0.5 * (lower + upper)


__all__ = ["Chandrupatla", "first_point"]

