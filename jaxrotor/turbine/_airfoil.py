"""Airfoil polars and their periodic, differentiable interpolation in angle of attack.

An :class:`Airfoil` is one polar table (lift, drag and moment coefficients against angle
of attack over the full circle, -180..180 deg, as AeroDyn requires). A blade uses a
:class:`PolarTable`: the polars of all its sections resampled onto one common angle grid,
the union of every airfoil's breakpoints. Linear interpolation on the union grid
reproduces each airfoil's own linear interpolation exactly (AeroDyn's ``InterpOrd = 1``),
and one sorted search serves all sections at once, so lookups vectorise over the blade.
"""

from __future__ import annotations

from collections.abc import Sequence

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from .. import _validate as check

_FULL_CIRCLE_TOL = 1e-6  # rad: how close the table ends must be to -pi and +pi

COMPARE_ALL_MAX_BREAKPOINTS = 128
"""The longest angle grid :meth:`PolarTable.coefficients` searches by comparing against every
breakpoint at once; a longer one is searched by bisection."""


def wrap_angle(alpha: Float[Array, "..."]) -> Float[Array, "..."]:
    r"""Wrap an angle into $[-\pi, \pi)$.

    Args:
        alpha: angle, rad, any shape.

    Returns:
        The wrapped angle, rad, same shape.
    """
    return jnp.mod(alpha + jnp.pi, 2.0 * jnp.pi) - jnp.pi


class Airfoil(eqx.Module):
    r"""One airfoil polar.

    Attributes:
        name: label (file name or airfoil designation).
        alpha: angles of attack, rad, shape (n,), strictly increasing from $-\pi$ to $\pi$.
        cl: lift coefficient, shape (n,).
        cd: drag coefficient, shape (n,).
        cm: pitching-moment coefficient, shape (n,) (zeros when not given).
    """

    name: str = eqx.field(static=True)
    alpha: Float[Array, " n"]
    cl: Float[Array, " n"]
    cd: Float[Array, " n"]
    cm: Float[Array, " n"]

    def __init__(self, name, alpha, cl, cd, cm=None):
        self.name = str(name)
        self.alpha = jnp.asarray(alpha, dtype=float)
        self.cl = jnp.asarray(cl, dtype=float)
        self.cd = jnp.asarray(cd, dtype=float)
        self.cm = jnp.zeros_like(self.alpha) if cm is None else jnp.asarray(cm, dtype=float)

    def __check_init__(self):
        owner = f"Airfoil({self.name!r})"
        check.same_shape(owner, alpha=self.alpha, cl=self.cl, cd=self.cd, cm=self.cm)
        check.increasing(owner, "alpha", self.alpha)
        for field in ("cl", "cd", "cm"):
            check.finite(owner, field, getattr(self, field))
        if check.is_concrete(self.alpha):
            a = np.asarray(self.alpha)
            if a.size < 2 or abs(a[0] + np.pi) > _FULL_CIRCLE_TOL or abs(a[-1] - np.pi) > _FULL_CIRCLE_TOL:
                raise check.InputError(
                    f"{owner}.alpha: the polar must cover -180..180 deg, got "
                    f"{np.degrees(a[0]):.4g}..{np.degrees(a[-1]):.4g} deg"
                )


class PolarTable(eqx.Module):
    r"""Polars of every blade section on one common angle-of-attack grid.

    Attributes:
        alpha: common grid, rad, shape (n_alpha,), from $-\pi$ to $\pi$.
        cl: lift coefficient per section, shape (n_sections, n_alpha).
        cd: drag coefficient per section, shape (n_sections, n_alpha).
        cm: pitching-moment coefficient per section, shape (n_sections, n_alpha).
        names: airfoil name of each section (static metadata).
    """

    alpha: Float[Array, " n_alpha"]
    cl: Float[Array, "n_sections n_alpha"]
    cd: Float[Array, "n_sections n_alpha"]
    cm: Float[Array, "n_sections n_alpha"]
    names: tuple[str, ...] = eqx.field(static=True)

    def __check_init__(self):
        owner = "PolarTable"
        check.increasing(owner, "alpha", self.alpha)
        n_sec = len(self.names)
        for field in ("cl", "cd", "cm"):
            v = getattr(self, field)
            if v.shape != (n_sec, self.alpha.shape[0]):
                raise check.InputError(
                    f"{owner}.{field}: expected shape ({n_sec}, {self.alpha.shape[0]}), got {v.shape}"
                )
            check.finite(owner, field, v)

    @classmethod
    def from_airfoils(cls, airfoils: Sequence[Airfoil], index: Sequence[int]) -> PolarTable:
        """Build the table for sections that use ``airfoils[index[i]]``.

        The common grid is the union of every airfoil's breakpoints (those closer than
        1e-9 rad merged), so linear interpolation on it reproduces each airfoil's own.

        Args:
            airfoils: the distinct polars.
            index: for each blade section, the (0-based) airfoil it uses.

        Returns:
            The :class:`PolarTable`, one row per entry of ``index``.

        Raises:
            InputError: an index does not name an airfoil.
        """
        index = [int(i) for i in index]
        for j, i in enumerate(index):
            if not 0 <= i < len(airfoils):
                raise check.InputError(
                    f"PolarTable: section {j} refers to airfoil {i + 1} (1-based), but only "
                    f"{len(airfoils)} airfoils are defined"
                )
        grid = np.unique(np.concatenate([np.asarray(af.alpha) for af in airfoils]))
        grid[0], grid[-1] = -np.pi, np.pi
        # merge breakpoints closer than 1e-9 rad (round-off between files)
        grid = grid[np.concatenate([[True], np.diff(grid) > 1e-9])]
        grid[-1] = np.pi

        def resample(af, field):
            return np.interp(grid, np.asarray(af.alpha), np.asarray(getattr(af, field)))

        tables = {f: np.stack([resample(airfoils[i], f) for i in index]) for f in ("cl", "cd", "cm")}
        return cls(
            alpha=jnp.asarray(grid),
            cl=jnp.asarray(tables["cl"]),
            cd=jnp.asarray(tables["cd"]),
            cm=jnp.asarray(tables["cm"]),
            names=tuple(airfoils[i].name for i in index),
        )

    def coefficients(self, alpha: Float[Array, " n"], section=None):
        r"""Lift, drag and moment coefficients of every section at its angle of attack.

        Linear interpolation, periodic in ``alpha`` (any real angle is wrapped into
        $[-\pi, \pi)$). Differentiable in ``alpha`` (piecewise-constant slope) and in the
        table values.

        Args:
            alpha: angle of attack per section, rad, shape (n_sections,), or any shape
                (n,) with ``section``.
            section: which table row each entry of ``alpha`` uses, int (n,); default
                ``0..n_sections-1`` (e.g. several blades flattened into one array).

        Returns:
            ``(cl, cd, cm)``, each shape of ``alpha``.
        """
        a = wrap_angle(alpha)
        n = self.alpha.shape[0]
        # compare_all (one vectorised comparison against every breakpoint) for a short table:
        # half the time of the binary-search loop in a right-hand side on the 57 breakpoints
        # of the bundled polars (0.68 vs 1.5 us per 51 sections on CPU); its cost grows with
        # the table, so a long one (CCBlade's 7201-point resampled splines: 120 against
        # 2.4 us) takes the binary search
        method = "compare_all" if n <= COMPARE_ALL_MAX_BREAKPOINTS else "scan"
        j = jnp.clip(jnp.searchsorted(self.alpha, a, side="right", method=method) - 1, 0, n - 2)
        a0 = self.alpha[j]
        t = (a - a0) / (self.alpha[j + 1] - a0)
        rows = jnp.arange(self.cl.shape[0]) if section is None else section

        def lerp(tab):
            return tab[rows, j] * (1.0 - t) + tab[rows, j + 1] * t

        return lerp(self.cl), lerp(self.cd), lerp(self.cm)


def spline_smoothed(
    airfoil: Airfoil,
    *,
    cl_smoothing: float = 0.01,
    cd_smoothing: float = 0.001,
    n_points: int = 7201,
) -> Airfoil:
    r"""The polar smoothed by splines as CCBlade's ``CCAirfoil`` does, resampled densely.

    CCBlade fits ``scipy.interpolate.RectBivariateSpline`` in ($\alpha$ [rad], Re) with
    ``kx = min(n - 1, 3)``, ``ky = 1`` over a single-Reynolds table duplicated at
    $Re = 10^1$ and $10^{15}$, and smoothing ``s = 0.01`` on $c_l$, ``s = 0.001`` on
    $c_d$. This builds the same cubic smoothing spline in $\alpha$ once, at load time
    (numpy/scipy, not traced), and samples it on ``n_points`` equally spaced angles over
    -180..180 deg (0.05 deg by default), where the linear interpolation of
    :class:`PolarTable` then follows the spline to within ~1e-6. Use it to compare with
    CCBlade; AeroDyn interpolates the raw table linearly (the default here). $c_m$ is
    resampled linearly.

    Args:
        airfoil: the polar as read.
        cl_smoothing: the spline smoothing factor ``s`` on $c_l$.
        cd_smoothing: the spline smoothing factor ``s`` on $c_d$.
        n_points: number of equally spaced angles from -180 to 180 deg.

    Returns:
        The smoothed :class:`Airfoil`, ``n_points`` angles.
    """
    from scipy.interpolate import RectBivariateSpline

    a = np.asarray(airfoil.alpha)
    re = np.array([1e1, 1e15])
    kx = min(a.size - 1, 3)
    grid = np.linspace(-np.pi, np.pi, int(n_points))

    def smooth(values, s):
        spline = RectBivariateSpline(a, re, np.c_[values, values], kx=kx, ky=1, s=s)
        return spline.ev(grid, np.full_like(grid, 1e6))

    return Airfoil(
        name=airfoil.name,
        alpha=grid,
        cl=smooth(np.asarray(airfoil.cl), cl_smoothing),
        cd=smooth(np.asarray(airfoil.cd), cd_smoothing),
        cm=np.interp(grid, a, np.asarray(airfoil.cm)),
    )
