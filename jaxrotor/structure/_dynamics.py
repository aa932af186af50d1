r"""Blade and rotor assembly: mass, damping, stiffness, nonlinear and generalized-force terms
of the rotor/blade system (thesis Eqs. 3.12-3.35), as pure functions of the state.

Frames, signs, the energies and their operators: :class:`jaxrotor.structure.BladeOperators`
(the symbols are those of its module, :mod:`jaxrotor.structure`).

Equations of motion (Lagrange, Eq. 3.4), $D = M_{yy} - K_c$ (each term behind its
switch), $\psi$ the rotor azimuth, $\phi_j$ the azimuth of blade $j$:

$$\begin{bmatrix} M_{rr} & b_j^T \\ b_j & M \end{bmatrix}
\begin{bmatrix} \ddot\psi \\ \ddot q_j \end{bmatrix} =
\begin{bmatrix}
\tau + \sum_j \left(-2 \Omega\, q_j^T D \dot q_j + g \sin\phi_j \left(S_1 - \tfrac12 q_j^T K_m q_j\right)
+ g \cos\phi_j\, e_y^T q_j\right) \\
F_j + g \sin\phi_j\, e_y - C \dot q_j - \left(K - \Omega^2 D - g \cos\phi_j K_m\right) q_j
\end{bmatrix}$$

$$M_{rr} = J_h + \sum_j \left(A + q_j^T D q_j\right), \qquad C = \alpha M + \beta K \quad \text{(Rayleigh, Eq. 3.35)}.$$

??? cite "References"

    - D. Ju, "Modeling of a Wind Turbine Rotor-Blade System and its Applications", PhD
      thesis, University of Calgary, 2017, doi:10.11575/PRISM/26945.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from ._operators import BladeOperators, RotorModel, effective_stiffness, per_blade


def blade_azimuths(azimuth, n_blades: int):
    r"""Azimuth of each blade, $\phi_j = \psi + 2 \pi j / B$.

    Args:
        azimuth: rotor azimuth $\psi$, rad (blade 0 up at 0).
        n_blades: $B$.

    Returns:
        $\phi_j$, rad, shape (B,).
    """
    return azimuth + 2 * jnp.pi * jnp.arange(n_blades) / n_blades


def _blade_terms(ops: BladeOperators, options, q, qd, phi_j, omega, theta, g, smoothing):
    """Per-blade pieces of Eq. 3.35 (to be vmapped over blades)."""
    d = jnp.zeros_like(ops.mass)
    if options.inplane_softening:
        d = d + ops.inplane_mass(theta)
    if options.centrifugal_stiffening:
        d = d - ops.centrifugal
    b = ops.inplane_coupling(theta) if options.rotor_coupling else jnp.zeros_like(q)
    k_eff = effective_stiffness(ops, options, omega, theta, phi_j, g, q=q, crack_smoothing=smoothing)
    rhs_q = -k_eff @ q
    if options.damping:
        rhs_q = rhs_q - ops.damping @ qd
    rot_m = ops.inertia
    rot_rhs = jnp.asarray(0.0)
    if options.gravity:
        ey = ops.inplane_weight(theta)
        rhs_q = rhs_q + g * jnp.sin(phi_j) * ey
        s1 = ops.first_moment
        if options.gravity_stiffness and options.rotor_coupling:
            s1 = s1 - 0.5 * q @ ops.gravity_geometric @ q
        rot_rhs = rot_rhs + g * jnp.sin(phi_j) * s1
        if options.rotor_coupling:
            rot_rhs = rot_rhs + g * jnp.cos(phi_j) * (ey @ q)
    if options.rotor_coupling:
        rot_m = rot_m + q @ d @ q
        rot_rhs = rot_rhs - 2 * omega * (q @ d @ qd)
    return rot_m, rot_rhs, b, rhs_q


def _all_blade_terms(model: RotorModel, q, qdot, azimuth, rotor_speed, pitch, blade_forces):
    """:func:`_blade_terms` of every blade, with the generalized blade forces added."""
    nb = model.n_blades
    rot_m, rot_rhs, b, rhs_q = jax.vmap(
        lambda o, qq, qqd, ph, t: _blade_terms(o, model.options, qq, qqd, ph, rotor_speed, t,
                                               model.gravity, model.crack_smoothing)
    )(model.blades, q, qdot, blade_azimuths(azimuth, nb), per_blade(pitch, nb))
    if blade_forces is not None:
        rhs_q = rhs_q + blade_forces
    return rot_m, rot_rhs, b, rhs_q


def rotor_dynamics(model: RotorModel, q, qdot, azimuth, rotor_speed, pitch,
                   blade_forces=None, rotor_torque=0.0):
    r"""Mass matrix and right-hand side of the rotor/blade equations (thesis Eq. 3.35).

    Args:
        model: :class:`RotorModel` (full FEM or reduced).
        q: blade coordinates, shape (B, k).
        qdot: blade coordinate rates, shape (B, k).
        azimuth: rotor azimuth $\psi$, rad (blade 0 up at 0).
        rotor_speed: $\Omega = d\psi/dt$, rad/s.
        pitch: rad, scalar or shape (B,).
        blade_forces: generalized blade forces $F_j$, shape (B, k), e.g. from
            :func:`jaxrotor.structure.project_distributed_loads` (None: 0).
        rotor_torque: external torque $\tau$ about the rotor axis, N m (aero torque
            $T_a$ minus the generator torque on the low-speed shaft).

    Returns:
        ``(M, rhs)`` with ``M`` symmetric, shape (1 + B k, 1 + B k), and ``rhs``, shape
        (1 + B k,); the unknown vector is $[\ddot\psi, \ddot q_0, \dots, \ddot q_{B-1}]$.
    """
    nb = model.n_blades
    rot_m, rot_rhs, b, rhs_q = _all_blade_terms(model, q, qdot, azimuth, rotor_speed, pitch, blade_forces)
    m_rr = model.hub_inertia + jnp.sum(rot_m)
    mqq = jax.scipy.linalg.block_diag(*[model.blades.mass[j] for j in range(nb)])
    brow = b.reshape(-1)
    mass = jnp.block([[m_rr[None, None], brow[None, :]], [brow[:, None], mqq]])
    rhs = jnp.concatenate([(rotor_torque + jnp.sum(rot_rhs))[None], rhs_q.reshape(-1)])
    return mass, rhs


def accelerations(model: RotorModel, q, qdot, azimuth, rotor_speed, pitch, blade_forces=None,
                  rotor_torque=0.0, mass_inverse=None):
    """Rotor angular acceleration and blade accelerations from Eq. 3.35.

    The blade mass blocks are inverted blade by blade through a Schur complement on the
    single rotor DOF ($B$ small solves instead of one $1 + B k$ solve). The blade mass
    matrices are constant: pass their inverses ``mass_inverse`` (precomputed once, e.g. by
    :func:`jaxrotor.system.prepare`) to replace the solves by products.

    Args:
        model: :class:`RotorModel` (full FEM or reduced).
        q: blade coordinates, shape (B, k).
        qdot: blade coordinate rates, shape (B, k).
        azimuth: rotor azimuth, rad (blade 0 up at 0).
        rotor_speed: rad/s.
        pitch: rad, scalar or shape (B,).
        blade_forces: generalized blade forces, shape (B, k) (None: 0).
        rotor_torque: external torque about the rotor axis, N m.
        mass_inverse: the inverse of each blade's mass matrix, shape (B, k, k) (None:
            Cholesky solves).

    Returns:
        ``(acc_r, qdd)``: the rotor angular acceleration, rad/s^2, and the blade
        accelerations, shape (B, k).
    """
    rot_m, rot_rhs, b, rhs_q = _all_blade_terms(model, q, qdot, azimuth, rotor_speed, pitch, blade_forces)
    if mass_inverse is None:
        chol = jax.vmap(jnp.linalg.cholesky)(model.blades.mass)
        solve = jax.vmap(lambda c, v: jax.scipy.linalg.cho_solve((c, True), v))
        minv_rhs = solve(chol, rhs_q)
        minv_b = solve(chol, b)
    else:
        minv_rhs = jnp.einsum("bkl,bl->bk", mass_inverse, rhs_q)
        minv_b = jnp.einsum("bkl,bl->bk", mass_inverse, b)
    m_rr = model.hub_inertia + jnp.sum(rot_m)
    schur = m_rr - jnp.sum(b * minv_b)
    acc_r = (rotor_torque + jnp.sum(rot_rhs) - jnp.sum(b * minv_rhs)) / schur
    qdd = minv_rhs - minv_b * acc_r
    return acc_r, qdd


def energies(model: RotorModel, q, qdot, azimuth, rotor_speed, pitch):
    r"""Energies of the rotor/blade system, consistent with :func:`rotor_dynamics`.

    Args:
        model: :class:`RotorModel`.
        q: blade coordinates, shape (B, k).
        qdot: blade coordinate rates, shape (B, k).
        azimuth: rotor azimuth, rad.
        rotor_speed: rad/s.
        pitch: rad, scalar or shape (B,).

    Returns:
        A dict of energies, J:

        * ``kinetic``: total $T$ (hub, rigid rotation, deflection rates, coupling,
          $\Omega^2$ terms),
        * ``strain``: $\sum \frac12 q^T K q$ (Eq. 3.27; the crack is not included),
        * ``centrifugal``: $\frac12 \Omega^2 \sum q^T (K_c - M_{yy}) q$, the part of $-T$
          that acts as the thesis' centrifugal potential (Eq. 3.28; already inside
          ``kinetic`` with a minus sign),
        * ``gravity``: $\sum g \cos\phi_j (S_1 - \frac12 q^T K_m q) - g \sin\phi_j\, e_y^T q$
          (Eq. 3.29),
        * ``total``: ``kinetic + strain + gravity``, conserved without damping and external
          loads (when all coupling terms are on).
    """
    opt = model.options
    nb = model.n_blades
    phis = blade_azimuths(azimuth, nb)
    th = per_blade(pitch, nb)
    g = model.gravity

    def one(ops, qq, qqd, ph, t):
        d = jnp.zeros_like(ops.mass)
        if opt.inplane_softening:
            d = d + ops.inplane_mass(t)
        if opt.centrifugal_stiffening:
            d = d - ops.centrifugal
        kin = 0.5 * qqd @ ops.mass @ qqd + 0.5 * rotor_speed**2 * (ops.inertia + qq @ d @ qq)
        if opt.rotor_coupling:
            kin = kin + rotor_speed * ops.inplane_coupling(t) @ qqd
        strain = 0.5 * qq @ ops.stiffness @ qq
        grav = jnp.asarray(0.0)
        if opt.gravity:
            s1 = ops.first_moment
            if opt.gravity_stiffness:
                s1 = s1 - 0.5 * qq @ ops.gravity_geometric @ qq
            grav = g * jnp.cos(ph) * s1 - g * jnp.sin(ph) * ops.inplane_weight(t) @ qq
        return kin, strain, -0.5 * rotor_speed**2 * qq @ d @ qq, grav

    kin, strain, cf, grav = jax.vmap(one)(model.blades, q, qdot, phis, th)
    kinetic = 0.5 * model.hub_inertia * rotor_speed**2 + jnp.sum(kin)
    out = dict(kinetic=kinetic, strain=jnp.sum(strain), centrifugal=jnp.sum(cf),
               gravity=jnp.sum(grav))
    out["total"] = out["kinetic"] + out["strain"] + out["gravity"]
    return out
