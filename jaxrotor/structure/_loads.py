"""Loads and outputs of the structural model: the shape functions at blade positions, the
projection of distributed loads onto the generalized coordinates (thesis Eq. 3.31), the
tip deflections and the blade root bending moments by force summation.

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


def root_moments(model: RotorModel, radii, out_of_plane, in_plane, pitch, q, qddot, azimuth, rotor_speed,
                 rotor_acceleration=0.0):
    r"""Blade root bending moments by force summation (OpenFAST ElastoDyn ``RootMyb``,
    ``RootMxb``).

    The moment about the blade root of every load on the blade outboard of it (what
    ElastoDyn's ``MomH0B`` sums): aerodynamic, gravity, inertial (d'Alembert) and the
    centrifugal force acting on the deflected blade, with $x = r - r_h$ the distance from
    the root along the blade, $u_f$, $u_e$ the flap and edge deflections in the pitched
    frame b (:mod:`jaxrotor.structure`), $\theta$ the pitch, $\phi_j$ the blade azimuth
    (0 up), $\Omega$, $\dot\Omega$ the rotor speed and acceleration:

    $$f_f = p_f - \rho \left[\ddot u_f + \sin\theta \left(\dot\Omega r - \Omega^2 u_y\right)
    - g \sin\phi_j \sin\theta\right], \qquad
    f_e = p_e - \rho \left[\ddot u_e + \cos\theta \left(\dot\Omega r - \Omega^2 u_y\right)
    - g \sin\phi_j \cos\theta\right],$$

    $$f_z = \rho \left(\Omega^2 r - g \cos\phi_j\right), \qquad
    u_y = \sin\theta\, u_f + \cos\theta\, u_e, \qquad
    p_f = \cos\theta\, p_x + \sin\theta\, p_y, \quad p_e = -\sin\theta\, p_x + \cos\theta\, p_y,$$

    $$M_{yb} = \int_0^L \left(x f_f - u_f f_z\right) dx, \qquad
    M_{xb} = \int_0^L \left(x f_e - u_e f_z\right) dx$$

    (per unit length: $f$ the load on the blade, $p$ the aerodynamic part, $\ddot u$ the
    deflection accelerations $\partial u/\partial q\, \ddot q$, $f_z$ the radial load:
    centrifugal and gravity; the Coriolis and radial-acceleration terms of second order
    in the deflection and the pitch rate are neglected, as in the equations of motion).
    The deflection-dependent terms follow the model's switches, so that they are exactly
    the root-rotation row of its equations of motion: $-u f_z$'s centrifugal part is the
    rigid root rotation's share of the centrifugal stiffening $K_c$
    (``centrifugal_stiffening``; $\int F_c u' = \int \rho r u$ by parts), its gravity part
    that of $K_m$ (``gravity_stiffness``), $\Omega^2 u_y$ the in-plane softening
    (``inplane_softening``); gravity (``gravity``) in the plane of rotation only (no
    tilt). The rigid-rotation load $\dot\Omega r$ is always there (the hub accelerates the
    blade; with ``rotor_coupling`` off the deflections do not respond to it). With
    ``coupling_twist_sign`` $\ne 0$ the model's coupling and gravity vectors differ from
    these consistent-kinematics ones.

    Signs (ElastoDyn's right-handed blade frame b: $x_b$ along the flap direction,
    downwind at zero pitch; $y_b$ towards the trailing edge, i.e. against the rotation at
    zero pitch; $z_b$ along the pitch axis; $M$ the moment the blade exerts on the hub):
    ``RootMyb`` $= M \cdot y_b = M_{yb}$, positive for downwind (out-of-plane positive)
    loads; ``RootMxb`` $= M \cdot x_b = M_{xb}$, positive for edgewise loads towards the
    leading edge (the direction of rotation at zero pitch: the aerodynamic driving load;
    the weight of a blade going down, $\phi_j = 90°$). Cone and prebend are zero here.

    The aerodynamic integrals use the quadrature and the linear load interpolation of
    :func:`project_distributed_loads`; the mass integrals are the model's operators
    (``shape_mass_*``, ``shape_first_*``, ``blade_mass``, ``first_moment``, ``inertia``
    of :class:`jaxrotor.structure.BladeOperators`), so faults and point masses are
    included, and a reduced model's accelerations are its modes' (the force-summation
    method: no curvature of the modes enters).

    Args:
        model: the :class:`RotorModel`.
        radii: radii from the rotor apex where the loads are given, m, shape (P,),
            increasing.
        out_of_plane: aerodynamic load per unit length along the rotor axis (downwind)
            $p_x$, N/m, shape (B, P).
        in_plane: aerodynamic load per unit length in the direction of rotation $p_y$, N/m,
            shape (B, P).
        pitch: rad, scalar or shape (B,).
        q: blade coordinates, shape (B, k).
        qddot: blade coordinate accelerations, shape (B, k).
        azimuth: rotor azimuth $\psi$, rad (blade 0 up at 0).
        rotor_speed: $\Omega$, rad/s.
        rotor_acceleration: $\dot\Omega$, rad/s^2.

    Returns:
        ``(flap, edge)``: $M_{yb}$ (``RootMyb``) and $M_{xb}$ (``RootMxb``), N m, each
        shape (B,).

    ??? cite "References"

        - J. M. Jonkman, M. L. Buhl, "FAST User's Guide", NREL/EL-500-38230, 2005 (the
          blade coordinate system and the root-load outputs of ElastoDyn).
        - OpenFAST ElastoDyn, ``ElastoDyn.f90`` (``RootMxb = MomH0B . j1``,
          ``RootMyb = MomH0B . j2``; ``j1 = cos(pitch) i1 - sin(pitch) i2``,
          ``j2 = sin(pitch) i1 + cos(pitch) i2``).
    """
    nb = model.n_blades
    opt = model.options
    radii = jnp.asarray(radii, float)
    px = jnp.broadcast_to(jnp.asarray(out_of_plane, float), (nb, radii.shape[0]))
    py = jnp.broadcast_to(jnp.asarray(in_plane, float), (nb, radii.shape[0]))
    th = per_blade(pitch, nb)
    phi = azimuth + 2 * jnp.pi * jnp.arange(nb) / nb  # blade azimuths (blade_azimuths)
    w2 = rotor_speed**2
    g = model.gravity

    def one(props, ops, px_j, py_j, t, ph, qq, qdd):
        s, c = jnp.sin(t), jnp.cos(t)
        x, w = _load_quadrature(props)
        r = props.hub_radius + x
        fx, fy = jnp.interp(r, radii, px_j), jnp.interp(r, radii, py_j)
        aero_f = jnp.sum(w * x * (c * fx + s * fy))
        aero_e = jnp.sum(w * x * (-s * fx + c * fy))
        rh = props.hub_radius
        lever_f = ops.shape_first_f - rh * ops.shape_mass_f  # int rho x du_f/dq
        lever_e = ops.shape_first_e - rh * ops.shape_mass_e
        s_x = ops.first_moment - rh * ops.blade_mass  # int rho x
        i_xr = ops.inertia - rh * ops.first_moment  # int rho x r
        # in-plane inertial load per unit rho, integrated with the lever x
        inplane = rotor_acceleration * i_xr
        if opt.inplane_softening:
            inplane = inplane - w2 * (s * lever_f + c * lever_e) @ qq
        flap = aero_f - lever_f @ qdd - s * inplane
        edge = aero_e - lever_e @ qdd - c * inplane
        if opt.centrifugal_stiffening:  # the radial centrifugal force on the deflected blade
            flap = flap - w2 * ops.shape_first_f @ qq
            edge = edge - w2 * ops.shape_first_e @ qq
        if opt.gravity:
            flap = flap + g * jnp.sin(ph) * s * s_x
            edge = edge + g * jnp.sin(ph) * c * s_x
            if opt.gravity_stiffness:
                flap = flap + g * jnp.cos(ph) * ops.shape_mass_f @ qq
                edge = edge + g * jnp.cos(ph) * ops.shape_mass_e @ qq
        return flap, edge

    return jax.vmap(one)(model.elements, model.blades, px, py, th, phi, q, qddot)
