"""Loads and outputs of the structural model: the shape functions at blade positions, the
projection of distributed loads onto the generalized coordinates (thesis Eq. 3.31) and the
tip deflections.

??? cite "References"

    - D. Ju, "Modeling of a Wind Turbine Rotor-Blade System and its Applications", PhD
      thesis, University of Calgary, 2017, doi:10.11575/PRISM/26945.
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp

from .. import _validate as check
from . import elements as el
from ._operators import RotorModel, per_blade


def element_shape_at(props: el.ElementProperties, x):
    """Hermite shape functions at blade positions, as rows of the clamped one-direction FEM
    vector.

    Args:
        props: the element properties.
        x: positions along the blade from the root, m, shape (P,).

    Returns:
        The shape functions, shape (P, 2 m).
    """
    m = props.n_elements
    l = props.element_length
    e = jnp.clip(jnp.floor(x / l).astype(int), 0, m - 1)
    xi = x / l - e
    n, _, _ = el.hermite(xi, l)  # (P, 4)
    idx = 2 * e[:, None] + jnp.arange(4)[None, :]
    rows = jnp.zeros((x.shape[0], 2 * (m + 1))).at[jnp.arange(x.shape[0])[:, None], idx].add(n)
    return rows[:, 2:]


def _load_quadrature(props: el.ElementProperties):
    """Gauss points on every element (radii, weights), flattened (m K,)."""
    l = props.element_length
    x = ((jnp.arange(props.n_elements)[:, None] + el.GAUSS_XI[None, :]) * l).reshape(-1)
    w = jnp.tile(el.GAUSS_W * l, props.n_elements)
    return x, w


def project_distributed_loads(model: RotorModel, radii, out_of_plane, in_plane, pitch):
    r"""Generalized blade forces and blade torques from distributed loads (thesis Eq. 3.31).

    $$F = \int N^T \left(\frac{\partial U_x}{\partial q} p_x + \frac{\partial U_y}{\partial q} p_y\right) dx$$

    by Gauss quadrature on every element, with the loads interpolated linearly between the
    given radii (constant beyond the first and last one) and zero outside the blade.

    Args:
        model: the :class:`RotorModel`.
        radii: radii from the rotor apex where the loads are given, m, shape (P,),
            strictly increasing.
        out_of_plane: load per unit length along the rotor axis (downwind) $p_x$, N/m,
            shape (P,) or (B, P).
        in_plane: load per unit length in the direction of rotation $p_y$, N/m, shape (P,)
            or (B, P).
        pitch: rad, scalar or shape (B,).

    Returns:
        ``(forces, torque)``: the generalized forces in the model's coordinates, shape
        (B, k), and the aerodynamic torque of each blade about the rotor axis,
        $\int p_y r\, dr$, N m, shape (B,).

    Raises:
        InputError: concrete ``radii`` not strictly increasing (equinox's runtime error for
            traced ones).
    """
    nb = model.n_blades
    radii = jnp.asarray(radii, float)
    if check.is_concrete(radii):
        check.increasing("project_distributed_loads", "radii", radii)
    else:
        radii = eqx.error_if(radii, jnp.any(jnp.diff(radii) <= 0),
                             "project_distributed_loads.radii: must be strictly increasing")
    px = jnp.broadcast_to(jnp.asarray(out_of_plane, float), (nb, radii.shape[0]))
    py = jnp.broadcast_to(jnp.asarray(in_plane, float), (nb, radii.shape[0]))
    th = per_blade(pitch, nb)

    def one(props, ops, px_j, py_j, t):
        x, w = _load_quadrature(props)
        r = props.hub_radius + x
        fx = jnp.interp(r, radii, px_j)
        fy = jnp.interp(r, radii, py_j)
        nmat = element_shape_at(props, x)  # (Q, 2m)
        s, c = jnp.sin(t), jnp.cos(t)
        ff = nmat.T @ (w * (c * fx + s * fy))
        fe = nmat.T @ (w * (-s * fx + c * fy))
        f_full = jnp.concatenate([ff, fe])
        return ops.basis.T @ f_full, jnp.sum(w * fy * r)

    return jax.vmap(one)(model.elements, model.blades, px, py, th)


def tip_deflection(model: RotorModel, q, pitch):
    """Tip deflections out of plane and in plane.

    Args:
        model: the :class:`RotorModel`.
        q: blade coordinates, shape (B, k).
        pitch: rad, scalar or shape (B,).

    Returns:
        ``(out_of_plane, in_plane)``, m, each shape (B,): downwind (OpenFAST ``OoPDefl``)
        and in the direction of rotation (OpenFAST ``IPDefl`` is positive the other way).
    """
    th = per_blade(pitch, model.n_blades)
    uf = jnp.sum(model.blades.tip_f * q, -1)
    ue = jnp.sum(model.blades.tip_e * q, -1)
    return jnp.cos(th) * uf - jnp.sin(th) * ue, jnp.sin(th) * uf + jnp.cos(th) * ue
