r"""Euler-Bernoulli Hermite-cubic beam elements (thesis Sec. 3.3.1, Eqs. 3.6-3.11, 3.23-3.29).

Each blade is cut into $m$ elements of equal length $l = L / m$ along the blade axis
($x$ from the root, $0..L$, $L$ = ``tip_radius - hub_radius``). Within an element the
transverse deflection in one bending direction is

$$w(x) = N_1 w_1 + N_2 \theta_1 + N_3 w_2 + N_4 \theta_2, \qquad \xi = x / l \in [0, 1],$$

$$\begin{aligned}
N_1 &= 1 - 3 \xi^2 + 2 \xi^3 && \text{(Eq. 3.8)} \\
N_2 &= l\, (\xi - 2 \xi^2 + \xi^3) && \text{(Eq. 3.9)} \\
N_3 &= 3 \xi^2 - 2 \xi^3 && \text{(Eq. 3.10, with the minus sign the extracted text lost)} \\
N_4 &= l\, (\xi^3 - \xi^2) && \text{(Eq. 3.11)}
\end{aligned}$$

Deviation noted: Eq. 3.7 as extracted multiplies $N_2$ and $N_4$ by $l$ once more
($N_2\, l\, \theta$); with $N_2$, $N_4$ as written (they already carry a length) that would
be dimensionally wrong, so the nodal DOFs here are the standard (displacement m, slope rad).

Element integrals are evaluated with 6-point Gauss-Legendre quadrature, exact for every
integrand used (polynomials of degree $\le 11$): mass $\int \rho N^T N$, bending
$\int EI\, N''^T N''$, geometric (axial-force) stiffness $\int F(x)\, N'^T N'$ and the load
vectors $\int \rho N$, $\int \rho r N$.

Element properties are linear within an element: $\text{value}(\xi) = a + (b - a) \xi$;
the ``sampling`` switch of :func:`element_properties` decides $a$ and $b$ from the
stations:

* ``"mean"`` (default): constant per element, the element mean of the piecewise-linear
  station interpolation (computed exactly). The thesis assumes constant properties per
  element (Sec. 3.3.2); the mean conserves the blade mass of the station data exactly
  (the trapezoid integral), which a midpoint sample does not (the heavy root station).
* ``"midpoint"``: constant per element, the station interpolation at the element midpoint;
  this reproduces the reference frequencies of ``tests/structure/test_modal.py``
  (WindPACT, 15 elements, non-rotating, no twist: flap 1.213/3.593/7.833 Hz, edge
  1.833/6.195/14.30 Hz) but loses 10 % of the WindPACT blade mass (3913 kg vs 4356 kg) and
  its frequencies sit 1.4-3 % below the converged values (the ``"mean"`` 15-element model
  is within +0.3 % (flap) and +1.6 % (edge) of them).
* ``"linear"``: the station interpolation at both element ends, linear in between.

??? cite "References"

    - D. Ju, "Modeling of a Wind Turbine Rotor-Blade System and its Applications", PhD
      thesis, University of Calgary, 2017, doi:10.11575/PRISM/26945.
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from .. import _validate as check

_GX, _GW = np.polynomial.legendre.leggauss(6)
GAUSS_XI = jnp.asarray(0.5 * (_GX + 1.0))  # points on [0, 1]
"""The 6 Gauss-Legendre points on $[0, 1]$, shape (6,)."""
GAUSS_W = jnp.asarray(0.5 * _GW)  # weights on [0, 1] (sum 1)
"""The 6 Gauss-Legendre weights on $[0, 1]$ (sum 1), shape (6,)."""

SAMPLINGS = ("mean", "midpoint", "linear")
"""The ``sampling`` choices of :func:`element_properties` (module docstring)."""


def hermite(xi, l):
    r"""Hermite cubic shape functions and their $x$-derivatives at $\xi = x / l$
    (module docstring).

    Args:
        xi: local coordinate(s) $\xi$, any shape ``S``.
        l: element length, m (broadcasts with ``xi``).

    Returns:
        ``(N, dN, ddN)``, each of shape ``S + (4,)``: $N$ (-, m, -, m), $dN/dx$ (1/m, -,
        1/m, -), $d^2N/dx^2$ (1/m^2, 1/m, 1/m^2, 1/m).
    """
    xi = jnp.asarray(xi)
    l = jnp.asarray(l)
    x2, x3 = xi**2, xi**3
    n = jnp.stack([1 - 3 * x2 + 2 * x3, l * (xi - 2 * x2 + x3), 3 * x2 - 2 * x3, l * (x3 - x2)], -1)
    dn = jnp.stack([(-6 * xi + 6 * x2) / l, 1 - 4 * xi + 3 * x2, (6 * xi - 6 * x2) / l, 3 * x2 - 2 * xi], -1)
    ddn = jnp.stack(
        [(-6 + 12 * xi) / l**2, (-4 + 6 * xi) / l, (6 - 12 * xi) / l**2, (6 * xi - 2) / l], -1
    )
    return n, dn, ddn


class ElementProperties(eqx.Module):
    """Per-element blade properties of one blade (m elements, linear within each element).

    Attributes:
        hub_radius: rotor apex to blade root, m.
        length: blade length $L$, m (elements are uniform, $l = L / m$).
        mass_density: mass per unit length, kg/m, shape (m, 2): values at the element start
            and end.
        flap_stiffness: principal flapwise bending stiffness, N m^2, shape (m, 2).
        edge_stiffness: principal edgewise bending stiffness, N m^2, shape (m, 2).
        twist: structural twist, rad, shape (m, 2) (positive towards feather, like pitch).
    """

    hub_radius: Float[Array, ""]
    length: Float[Array, ""]
    mass_density: Float[Array, "m 2"]
    flap_stiffness: Float[Array, "m 2"]
    edge_stiffness: Float[Array, "m 2"]
    twist: Float[Array, "m 2"]

    @property
    def n_elements(self) -> int:
        """Number of elements $m$."""
        return self.mass_density.shape[-2]

    @property
    def element_length(self):
        """Element length $l = L / m$, m."""
        return self.length / self.n_elements

    @property
    def node_x(self):
        """Node positions along the blade from the root (root node included), m, (m + 1,)."""
        return jnp.linspace(0.0, 1.0, self.n_elements + 1) * self.length

    def at(self, field: str, xi):
        """A property at local coordinates of every element (linear within the element).

        Args:
            field: the attribute name (``"mass_density"``, ``"flap_stiffness"``, ...).
            xi: local coordinates, shape (K,).

        Returns:
            The values, shape (m, K).
        """
        v = getattr(self, field)
        return v[:, :1] + (v[:, 1:] - v[:, :1]) * xi[None, :]


def _cumint(xs, ys, s):
    """Exact integral from xs[0] to s of the piecewise-linear interpolant of (xs, ys)."""
    s = jnp.asarray(s)[..., None]
    x0, x1, y0, y1 = xs[:-1], xs[1:], ys[:-1], ys[1:]
    t = jnp.clip(s, x0, x1)
    yt = y0 + (y1 - y0) * (t - x0) / (x1 - x0)
    return jnp.sum(0.5 * (t - x0) * (y0 + yt), axis=-1)


def element_properties(blade, hub_radius, tip_radius, n_elements: int = 15, sampling: str = "mean"):
    r"""Element properties of one blade from the structural stations.

    Args:
        blade: :class:`jaxrotor.StructuralBlade` (stations at ``span_fraction`` $\times L$).
        hub_radius: rotor apex to blade root, m.
        tip_radius: rotor apex to blade tip, m ($L$ = ``tip_radius - hub_radius``).
        n_elements: number of equal elements (thesis: 15). Static.
        sampling: one of :data:`SAMPLINGS`: ``"mean"``, ``"midpoint"`` or ``"linear"``
            (module docstring).

    Returns:
        :class:`ElementProperties`.

    Raises:
        InputError: ``n_elements`` is not an integer >= 1, or ``sampling`` is not one of
            :data:`SAMPLINGS`.
    """
    if not isinstance(n_elements, (int, np.integer)) or n_elements < 1:
        raise check.InputError(f"element_properties.n_elements: must be an integer >= 1, got {n_elements!r}")
    check.one_of("element_properties.sampling", sampling, SAMPLINGS)
    hub_radius = jnp.asarray(hub_radius, float)
    length = jnp.asarray(tip_radius, float) - hub_radius
    s = blade.span_fraction
    edges = jnp.linspace(0.0, 1.0, n_elements + 1)
    fields = {
        "mass_density": blade.mass_density,
        "flap_stiffness": blade.flap_stiffness,
        "edge_stiffness": blade.edge_stiffness,
        "twist": blade.structural_twist,
    }
    out = {}
    for name, y in fields.items():
        if sampling == "mean":
            c = _cumint(s, y, edges)
            v = (c[1:] - c[:-1]) / (edges[1:] - edges[:-1])
            v = jnp.stack([v, v], -1)
        elif sampling == "midpoint":
            v = jnp.interp(0.5 * (edges[1:] + edges[:-1]), s, y)
            v = jnp.stack([v, v], -1)
        else:
            v = jnp.interp(edges, s, y)
            v = jnp.stack([v[:-1], v[1:]], -1)
        out[name] = v
    return ElementProperties(hub_radius=hub_radius, length=length, **out)


# ----------------------------------------------------------------------------------------
# element matrices, all with shape (m, 4, 4) or (m, 4); DOFs (w1, theta1, w2, theta2)
# ----------------------------------------------------------------------------------------


def _shape_at_gauss(props: ElementProperties):
    l = props.element_length
    return hermite(GAUSS_XI, l), l


def element_mass(props: ElementProperties):
    r"""Consistent element mass matrices $\int_0^l \rho N^T N\, dx$ (Eq. 3.26, the
    $\dot q^T \int N^2\, \dot q$ terms).

    Args:
        props: the element properties.

    Returns:
        The matrices, kg (on the displacement DOFs), shape (m, 4, 4).
    """
    (n, _, _), l = _shape_at_gauss(props)
    rho = props.at("mass_density", GAUSS_XI)  # (m, K)
    return l * jnp.einsum("k,mk,ki,kj->mij", GAUSS_W, rho, n, n)


def element_bending(props: ElementProperties, stiffness):
    r"""Element bending stiffness matrices $\int_0^l EI\, N''^T N''\, dx$ (Eq. 3.27).

    Args:
        props: the element properties.
        stiffness: $EI$ at the Gauss points (:data:`GAUSS_XI`), N m^2, shape (m, K).

    Returns:
        The matrices, N/m (on the displacement DOFs), shape (m, 4, 4).
    """
    (_, _, ddn), l = _shape_at_gauss(props)
    return l * jnp.einsum("k,mk,ki,kj->mij", GAUSS_W, stiffness, ddn, ddn)


def element_geometric(props: ElementProperties, axial_force):
    r"""Element geometric stiffness matrices $\int_0^l F(x)\, N'^T N'\, dx$ (Eqs.
    3.16-3.19, 3.28).

    Args:
        props: the element properties.
        axial_force: the axial force $F$ (tension positive) at the Gauss points, N (or per
            unit of its scale, e.g. per (rad/s)^2), shape (m, K).

    Returns:
        The matrices, N/m (on the displacement DOFs) per unit of ``axial_force``'s scale,
        shape (m, 4, 4).
    """
    (_, dn, _), l = _shape_at_gauss(props)
    return l * jnp.einsum("k,mk,ki,kj->mij", GAUSS_W, axial_force, dn, dn)


def element_weighted_shape(props: ElementProperties, weight_power: int = 0, weight=None):
    r"""Element load vectors $\int_0^l \rho(x)\, r(x)^p\, w(x)\, N(x)\, dx$.

    $r$ = ``hub_radius`` $+ x$ is the distance from the rotor apex; $p = 0$ gives the weight
    vector (Eq. 3.29), $p = 1$ the thesis' $E$ (rotor coupling, Eq. 3.30).

    Args:
        props: the element properties.
        weight_power: $p$.
        weight: an optional extra weight $w$ at the Gauss points, shape (m, K) (None: 1).

    Returns:
        The vectors, kg m^p (on the displacement DOFs), shape (m, 4).
    """
    (n, _, _), l = _shape_at_gauss(props)
    rho = props.at("mass_density", GAUSS_XI)
    if weight is not None:
        rho = rho * weight
    r = props.hub_radius + (jnp.arange(props.n_elements)[:, None] + GAUSS_XI[None, :]) * l
    return l * jnp.einsum("k,mk,ki->mi", GAUSS_W, rho * r**weight_power, n)


def element_integral(props: ElementProperties, power: int):
    r"""$\int_0^l \rho\, r^p\, dx$ per element: the mass ($p = 0$), first ($p = 1$) and second
    ($p = 2$) moment about the rotor apex.

    Args:
        props: the element properties.
        power: $p$.

    Returns:
        The integrals, kg m^p, shape (m,).
    """
    l = props.element_length
    rho = props.at("mass_density", GAUSS_XI)
    r = props.hub_radius + (jnp.arange(props.n_elements)[:, None] + GAUSS_XI[None, :]) * l
    return l * jnp.sum(GAUSS_W * rho * r**power, axis=-1)


def outboard_integral(props: ElementProperties, power: int):
    r"""$\int_x^L \rho(s)\, r(s)^p\, ds$ at the Gauss points of every element.

    $p = 1$ gives the centrifugal axial force per unit $\Omega^2$ (Eq. 3.16: N / (rad/s)^2),
    $p = 0$ the outboard mass (gravity axial force per unit $g$, kg).

    Args:
        props: the element properties.
        power: $p$.

    Returns:
        The integrals, kg m^p, shape (m, K).
    """
    m = props.n_elements
    l = props.element_length
    per_element = element_integral(props, power)  # (m,)
    beyond = jnp.cumsum(per_element[::-1])[::-1] - per_element  # elements e+1..m-1
    # within the element: int_{xi}^{1} rho r^p l dxi', nested Gauss on [xi, 1]
    xi = GAUSS_XI[:, None] + (1.0 - GAUSS_XI[:, None]) * GAUSS_XI[None, :]  # (K, K)
    jac = (1.0 - GAUSS_XI) * l  # (K,)
    rho_a = props.mass_density[:, 0][:, None, None]
    rho_b = props.mass_density[:, 1][:, None, None]
    rho = rho_a + (rho_b - rho_a) * xi[None]
    r = props.hub_radius + (jnp.arange(m)[:, None, None] + xi[None]) * l
    within = jac[None, :] * jnp.sum(GAUSS_W[None, None, :] * rho * r**power, axis=-1)
    return beyond[:, None] + within


def assemble(element_mats, n_elements: int):
    r"""Assemble the element matrices (or vectors) of one bending direction.

    The root node is clamped (its two DOFs dropped).

    Args:
        element_mats: element matrices, shape (m, 4, 4), or vectors, shape (m, 4).
        n_elements: $m$ (static).

    Returns:
        The global matrix, shape (2m, 2m), or vector, shape (2m,); DOFs
        $(w_i, \theta_i)$, $i = 1..m$.
    """
    idx = 2 * jnp.arange(n_elements)[:, None] + jnp.arange(4)[None, :]  # (m, 4)
    n = 2 * (n_elements + 1)
    if element_mats.ndim == 2:
        full = jnp.zeros((n,), element_mats.dtype).at[idx].add(element_mats)
        return full[2:]
    full = jnp.zeros((n, n), element_mats.dtype).at[idx[:, :, None], idx[:, None, :]].add(element_mats)
    return full[2:, 2:]
