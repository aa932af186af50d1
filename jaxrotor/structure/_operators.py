"""Structural operators of the rotor/blade system (thesis Eqs. 3.12-3.32): the mass, stiffness,
geometric-stiffness, coupling and weight terms of one blade assembled from the element
matrices, Rayleigh damping, and the rotor model that stacks them per blade.

Frames and signs (all SI, angles in rad)
----------------------------------------
Rotating hub frame per blade: ``x`` along the rotor axis, downwind (out of plane); ``y`` in
the rotor plane, in the direction the blade moves (rotor speed ``Omega > 0``); ``z`` radial
along the undeformed blade. Azimuth ``phi_j = azimuth + 2 pi j / B`` of blade ``j`` (0-based)
is 0 with the blade pointing up (OpenFAST convention; the thesis measures it from the
horizontal, so its ``sin phi``/``cos phi`` are swapped with ours). Gravity in the hub frame:
``g_z = -g cos(phi_j)``, ``g_y = +g sin(phi_j)``, no out-of-plane part (no tilt, as in the
thesis; the OpenFAST deck's -5 deg tilt is ignored).

For a rotor turning clockwise seen from upwind (OpenFAST), this frame is the mirror image of
OpenFAST's right-handed hub frame: OpenFAST's ``IPDefl`` is minus our in-plane deflection.
Only physical directions enter the equations, so nothing else changes.

Blade DOFs ``q = [q_f, q_e]`` are nodal (displacement, slope) pairs of the flapwise and
edgewise deflections in the *pitched, untwisted* blade frame (thesis ``u^g``, frame b): at
pitch ``theta`` (positive towards feather) the flap direction is ``cos(theta) x + sin(theta) y``
and the edge direction (towards the leading edge) ``-sin(theta) x + cos(theta) y``; so

    u_x = cos(theta) u_f - sin(theta) u_e,     u_y = sin(theta) u_f + cos(theta) u_e.

Structural twist ``theta_t`` (positive towards feather, adds to pitch as in ElastoDyn) turns
the principal axes away from frame b and couples flap and edge stiffness (Eq. 3.15):
``EI_ff = EIf c^2 + EIe s^2, EI_ee = EIf s^2 + EIe c^2, EI_fe = (EIf - EIe) s c``.

Energies (to second order in the deflection), per blade, with ``r = r_h + x`` and the
axial foreshortening ``w(x) = 1/2 int_0^x (u_f'^2 + u_e'^2)`` (Eq. 3.18; the sum is invariant
under the twist rotation, so the twist terms of Eq. 3.18 cancel):

    T_j = 1/2 qd^T M qd + 1/2 Omega^2 (A - q^T Kc q + q^T M_yy(theta) q) + Omega b(theta)^T qd
    V_j = 1/2 q^T K q + g cos(phi_j) (S1 - 1/2 q^T Km q) - g sin(phi_j) e_y(theta)^T q
    T_hub = 1/2 J_h Omega^2                                                   (Eq. 3.14)

with ``M = int rho N^T N`` (Eq. 3.26), ``K`` the twist-coupled bending stiffness (Eq. 3.27),
``Kc = int F_c N'^T N'``, ``F_c(x) = int_x^L rho r ds`` (centrifugal axial force per Omega^2,
Eqs. 3.16-3.17, 3.19, 3.28), ``Km = int m_out N'^T N'`` with ``m_out = int_x^L rho ds``
(gravity axial force per g, Eqs. 3.20, 3.29), ``M_yy = int rho (dU_y/dq)^T (dU_y/dq)`` the
in-plane mass, ``b = int rho r dU_y/dq`` (thesis ``E``, rotor-elastic mass coupling, Eqs.
3.12-3.13, 3.30), ``e_y = int rho dU_y/dq`` the in-plane weight vector, ``A = int rho r^2``,
``S1 = int rho r``.

Deviations from the extracted thesis text, checked against the standard rotating-beam
kinematics ``v = d(u)/dt + omega x R``:

* the thesis velocity (Eq. 3.12) omits ``omega x u``; its square adds ``1/2 Omega^2 int rho u_y^2``
  to T: the in-plane (lead-lag) centrifugal softening ``-Omega^2 M_yy`` (switch
  ``inplane_softening``; ``False`` reproduces the thesis, whose edge terms equal the flap
  terms);
* the thesis puts the twist angle into the rotor-coupling and gravity factors
  (``sin(theta) cos(theta_t) - cos(theta) sin(theta_t)``, Eqs. 3.26, 3.29) while its stiffness
  (Eq. 3.15) treats the DOFs as frame-b deflections; with DOFs in frame b, consistent
  kinematics give pitch only (default). ``StructureOptions.coupling_twist_sign = -1``
  reproduces the thesis' factors;
* the centrifugal term is kinetic (it depends on Omega = d(azimuth)/dt), which is what makes
  the thesis' ``M_rr = J_h + A - q^T B q`` and ``N_r = -2 Omega q^T B qd`` (Eq. 3.30); we derive
  both from T, so the equations conserve ``T + V`` exactly;
* pitch is a prescribed parameter: pitch-rate terms are not included.

The generic :class:`BladeOperators` holds these matrices in any generalized coordinates:
the FEM nodal DOFs, or the modal coordinates of a reduced model (``reduced.py``).
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
from jaxtyping import Array, Float

from .. import _validate as check
from . import elements as el


class StructureOptions(eqx.Module):
    """Switches for every term of the thesis energy expressions (all static).

    Attributes:
        twist_coupling: flap-edge stiffness coupling by structural twist (Eq. 3.15).
        centrifugal_stiffening: axial centrifugal force geometric stiffness (Eqs. 3.16-3.19).
        inplane_softening: the ``-Omega^2 M_yy`` in-plane term that the thesis omits.
        gravity: gravity loads (in-plane weight, rotor torque) (Eq. 3.20).
        gravity_stiffness: geometric stiffness of the gravity axial force (Eq. 3.20).
        rotor_coupling: rotor-elastic coupling: the mass coupling ``b``, the deflection-dependent
            rotor inertia and the nonlinear terms of Eq. 3.30 (thesis: off for FAST comparisons).
        damping: Rayleigh damping (Eq. 3.35).
        coupling_twist_sign: 0 (default): the in-plane projection of the DOFs in the rotor
            coupling and gravity-load vectors uses the pitch only (consistent kinematics for
            DOFs in the pitched frame). -1: the thesis' Eqs. 3.26/3.29 as extracted, angle
            ``pitch - twist`` (``sin(theta) cos(theta_t) - cos(theta) sin(theta_t)``); +1: angle
            ``pitch + twist``. ``M_yy`` always uses the pitch only. Any choice keeps the
            equations Lagrangian (energy-consistent).
    """

    twist_coupling: bool = eqx.field(static=True, default=True)
    centrifugal_stiffening: bool = eqx.field(static=True, default=True)
    inplane_softening: bool = eqx.field(static=True, default=True)
    gravity: bool = eqx.field(static=True, default=True)
    gravity_stiffness: bool = eqx.field(static=True, default=True)
    rotor_coupling: bool = eqx.field(static=True, default=True)
    damping: bool = eqx.field(static=True, default=True)
    coupling_twist_sign: int = eqx.field(static=True, default=0)

    @classmethod
    def thesis(cls, **kw):
        """The thesis' model: no in-plane softening (its Eq. 3.12) and the twist in the
        coupling and gravity projections (its Eqs. 3.26, 3.29)."""
        kw = {"inplane_softening": False, "coupling_twist_sign": -1, **kw}
        return cls(**kw)


class BladeOperators(eqx.Module):
    """Structural operators of one blade in generalized coordinates ``q`` (size k).

    For the FEM, ``q = [q_f, q_e]`` (k = 4 m, nodal DOFs, root clamped); for a reduced model,
    modal coordinates with ``q_fem = basis @ q``. Units: kg, N/m, kg m (per unit of q).

    Attributes:
        mass: M (k, k). mass_ff, mass_ee, mass_fe: the parts of M from flap x flap, edge x edge,
            flap x edge DOFs (``M = mass_ff + mass_ee + mass_fe + mass_fe^T``).
        stiffness: elastic K (k, k) (twist-coupled when the switch is on).
        centrifugal: Kc (k, k), per (rad/s)^2. gravity_geometric: Km (k, k), per m/s^2.
        damping: Rayleigh C (k, k).
        coupling_f, coupling_e: the ``sin(pitch)`` and ``cos(pitch)`` parts of the coupling
            vector ``b`` (k,), kg m; with ``coupling_twist_sign = 0``, ``int rho r N`` on the flap
            and on the edge DOFs.
        weight_f, weight_e: the same for the in-plane weight vector ``e_y`` (``int rho N``), kg.
        tip_f, tip_e: tip flap / edge displacement per unit q (k,).
        crack_stiffness: stiffness change of an open crack (k, k); crack_curvature: the map
            from q to the cracked element's mean principal flap curvature (k,), 1/m.
        basis: (4 m, k) map to FEM DOFs (identity for the FEM).
        blade_mass, first_moment, inertia: ``int rho``, ``int rho r``, ``int rho r^2`` (kg, kg m,
            kg m^2), about the rotor apex.
        alpha, beta: Rayleigh coefficients (1/s, s).
    """

    mass: Float[Array, "k k"]
    mass_ff: Float[Array, "k k"]
    mass_ee: Float[Array, "k k"]
    mass_fe: Float[Array, "k k"]
    stiffness: Float[Array, "k k"]
    centrifugal: Float[Array, "k k"]
    gravity_geometric: Float[Array, "k k"]
    damping: Float[Array, "k k"]
    coupling_f: Float[Array, " k"]
    coupling_e: Float[Array, " k"]
    weight_f: Float[Array, " k"]
    weight_e: Float[Array, " k"]
    tip_f: Float[Array, " k"]
    tip_e: Float[Array, " k"]
    crack_stiffness: Float[Array, "k k"]
    crack_curvature: Float[Array, " k"]
    basis: Float[Array, "n k"]
    blade_mass: Float[Array, ""]
    first_moment: Float[Array, ""]
    inertia: Float[Array, ""]
    alpha: Float[Array, ""]
    beta: Float[Array, ""]

    def project(self, phi):
        """The operators in the coordinates ``q = phi @ p`` (Ritz projection); phi (k, k')."""
        mat = lambda a: phi.T @ a @ phi
        vec = lambda v: phi.T @ v
        return BladeOperators(
            mass=mat(self.mass), mass_ff=mat(self.mass_ff), mass_ee=mat(self.mass_ee),
            mass_fe=mat(self.mass_fe), stiffness=mat(self.stiffness),
            centrifugal=mat(self.centrifugal), gravity_geometric=mat(self.gravity_geometric),
            damping=mat(self.damping), coupling_f=vec(self.coupling_f),
            coupling_e=vec(self.coupling_e), weight_f=vec(self.weight_f),
            weight_e=vec(self.weight_e), tip_f=vec(self.tip_f), tip_e=vec(self.tip_e),
            crack_stiffness=mat(self.crack_stiffness), crack_curvature=vec(self.crack_curvature),
            basis=self.basis @ phi, blade_mass=self.blade_mass, first_moment=self.first_moment,
            inertia=self.inertia, alpha=self.alpha, beta=self.beta,
        )

    # -- pitch-dependent combinations ------------------------------------------------------
    def inplane_mass(self, pitch):
        """``M_yy(theta) = int rho (dU_y/dq)^T (dU_y/dq)``, (k, k)."""
        s, c = jnp.sin(pitch), jnp.cos(pitch)
        return s**2 * self.mass_ff + c**2 * self.mass_ee + s * c * (self.mass_fe + self.mass_fe.T)

    def inplane_coupling(self, pitch):
        """``b(theta) = int rho r dU_y/dq`` (thesis ``M_rq``), (k,)."""
        return jnp.sin(pitch) * self.coupling_f + jnp.cos(pitch) * self.coupling_e

    def inplane_weight(self, pitch):
        """``e_y(theta) = int rho dU_y/dq``, (k,)."""
        return jnp.sin(pitch) * self.weight_f + jnp.cos(pitch) * self.weight_e


def _crack_factor(kappa, smoothing):
    if smoothing > 0:
        return jax.nn.sigmoid(kappa / smoothing)
    return jnp.where(kappa > 0, 1.0, 0.0)


def effective_stiffness(ops: BladeOperators, options: StructureOptions, rotor_speed, pitch,
                        azimuth=0.0, gravity=9.80665, q=None, crack_smoothing: float = 0.0,
                        crack_open=None):
    """Linearised stiffness of one blade at fixed rotor speed (rad/s), pitch and azimuth (rad):
    ``K + Omega^2 (Kc - M_yy) - g cos(phi) Km [+ crack]``, (k, k).

    The crack term is added when its element is in tension: with ``q`` given, from the
    curvature sign (bilinear stiffness); else when ``crack_open`` is True.
    """
    k = ops.stiffness
    if options.centrifugal_stiffening:
        k = k + rotor_speed**2 * ops.centrifugal
    if options.inplane_softening:
        k = k - rotor_speed**2 * ops.inplane_mass(pitch)
    if options.gravity and options.gravity_stiffness:
        k = k - gravity * jnp.cos(azimuth) * ops.gravity_geometric
    if q is not None:
        k = k + _crack_factor(ops.crack_curvature @ q, crack_smoothing) * ops.crack_stiffness
    elif crack_open is not None:
        k = k + jnp.asarray(crack_open, float) * ops.crack_stiffness
    return k


class RotorModel(eqx.Module):
    """Structural model of the rotor: B blades (operators stacked on a leading axis) and the
    rotor azimuth DOF with the hub (and drivetrain-equivalent) inertia (Eqs. 3.32-3.35).

    Attributes:
        blades: :class:`BladeOperators` with leading axis B on every array.
        elements: :class:`elements.ElementProperties` per blade (leading axis B), for the load
            projection and shape functions.
        hub_inertia: kg m^2 (rotor-side; add the generator inertia referred to the low-speed
            shaft for a rigid drivetrain).
        gravity: m/s^2.
        options: :class:`StructureOptions` (static).
        n_blades: B (static). crack_smoothing: curvature scale of the smoothed bilinear
            crack switch, 1/m (0: sharp), static.
    """

    blades: BladeOperators
    elements: el.ElementProperties
    hub_inertia: Float[Array, ""]
    gravity: Float[Array, ""]
    options: StructureOptions = eqx.field(static=True)
    n_blades: int = eqx.field(static=True)
    crack_smoothing: float = eqx.field(static=True, default=0.0)

    @property
    def n_dof(self) -> int:
        """Generalized coordinates per blade."""
        return self.blades.mass.shape[-1]

    def with_options(self, options: StructureOptions) -> "RotorModel":
        """The same operators with other switches (twist coupling is built into the stiffness:
        rebuild the model to change it)."""
        import dataclasses

        return dataclasses.replace(self, options=options)

    def blade(self, j: int) -> BladeOperators:
        """The operators of blade ``j`` (0-based)."""
        return jax.tree_util.tree_map(lambda a: a[j], self.blades)


def per_blade(x, nb):
    """Broadcast ``x`` (a scalar or (B,), e.g. the pitch) to one value per blade, (B,)."""
    return jnp.broadcast_to(jnp.asarray(x, float), (nb,))


# ----------------------------------------------------------------------------------------
# building the FEM operators
# ----------------------------------------------------------------------------------------


def _two_direction(a_ff, a_ee, a_fe=None):
    z = jnp.zeros_like(a_ff)
    a_fe = z if a_fe is None else a_fe
    return jnp.block([[a_ff, a_fe], [a_fe.T, a_ee]])


def fem_operators(props: el.ElementProperties, options: StructureOptions = StructureOptions(),
                  crack=None) -> BladeOperators:
    """FEM operators of one blade (Eqs. 3.26-3.29 assembled, Eq. 3.32), k = 4 m.

    Args:
        props: element properties. options: switches (twist coupling is applied here).
        crack: ``None`` or ``(element, fraction, side)``: the open crack lowers the element's
            principal flap stiffness by ``fraction``; ``side = +1`` opens under positive
            (downwind-bending) curvature. See ``faults.py``.

    Rayleigh coefficients are left at zero; see :func:`with_rayleigh_damping`.
    """
    m = props.n_elements
    n = 2 * m
    asm = lambda a: el.assemble(a, m)
    mass1 = asm(el.element_mass(props))
    xi = el.GAUSS_XI
    eif, eie = props.at("flap_stiffness", xi), props.at("edge_stiffness", xi)
    if options.twist_coupling:
        tw = props.at("twist", xi)
        c, s = jnp.cos(tw), jnp.sin(tw)
        k_ff = asm(el.element_bending(props, eif * c**2 + eie * s**2))
        k_ee = asm(el.element_bending(props, eif * s**2 + eie * c**2))
        k_fe = asm(el.element_bending(props, (eif - eie) * s * c))
    else:
        k_ff = asm(el.element_bending(props, eif))
        k_ee = asm(el.element_bending(props, eie))
        k_fe = jnp.zeros_like(k_ff)
    kc1 = asm(el.element_geometric(props, el.outboard_integral(props, 1)))
    km1 = asm(el.element_geometric(props, el.outboard_integral(props, 0)))
    z = jnp.zeros((n,))
    sgn = options.coupling_twist_sign
    if sgn not in (-1, 0, 1):
        raise check.InputError(f"StructureOptions.coupling_twist_sign: must be -1, 0 or 1, got {sgn!r}")
    if sgn == 0:
        vecs = {p: (jnp.concatenate([asm(el.element_weighted_shape(props, p)), z]),
                    jnp.concatenate([z, asm(el.element_weighted_shape(props, p))])) for p in (0, 1)}
    else:
        # in-plane part of the DOFs at angle pitch + sgn * twist(x):
        # sin(th + a) N_f + cos(th + a) N_e = sin(th) (cos a N_f - sin a N_e) + cos(th) (sin a N_f + cos a N_e)
        a = sgn * props.at("twist", xi)
        ws = lambda p, w: asm(el.element_weighted_shape(props, p, w))
        vecs = {p: (jnp.concatenate([ws(p, jnp.cos(a)), -ws(p, jnp.sin(a))]),
                    jnp.concatenate([ws(p, jnp.sin(a)), ws(p, jnp.cos(a))])) for p in (0, 1)}
    zz = jnp.zeros((n, n))
    tip = jnp.zeros((n,)).at[n - 2].set(1.0)

    crack_k = jnp.zeros((2 * n, 2 * n))
    crack_kappa = jnp.zeros((2 * n,))
    if crack is not None:
        e_idx, frac, side = crack
        # the cracked element alone, principal flap direction at its (mean) twist
        sel = jnp.zeros((m,)).at[e_idx].set(1.0)[:, None]
        tw = props.at("twist", xi) if options.twist_coupling else jnp.zeros_like(eif)
        c, s = jnp.cos(tw), jnp.sin(tw)
        d = -frac * eif * sel
        dk = _two_direction(asm(el.element_bending(props, d * c**2)),
                            asm(el.element_bending(props, d * s**2)),
                            asm(el.element_bending(props, d * s * c)))
        crack_k = dk
        l = props.element_length
        # mean curvature (theta_2 - theta_1) / l of the element, flap and edge parts
        g = jnp.zeros((2 * (m + 1),)).at[2 * e_idx + 1].set(-1.0 / l).at[2 * e_idx + 3].set(1.0 / l)[2:]
        twm = jnp.mean(tw[e_idx])
        crack_kappa = side * jnp.concatenate([jnp.cos(twm) * g, jnp.sin(twm) * g])

    return BladeOperators(
        mass=_two_direction(mass1, mass1),
        mass_ff=_two_direction(mass1, zz),
        mass_ee=_two_direction(zz, mass1),
        mass_fe=jnp.zeros((2 * n, 2 * n)),
        stiffness=_two_direction(k_ff, k_ee, k_fe),
        centrifugal=_two_direction(kc1, kc1),
        gravity_geometric=_two_direction(km1, km1),
        damping=jnp.zeros((2 * n, 2 * n)),
        coupling_f=vecs[1][0],
        coupling_e=vecs[1][1],
        weight_f=vecs[0][0],
        weight_e=vecs[0][1],
        tip_f=jnp.concatenate([tip, z]),
        tip_e=jnp.concatenate([z, tip]),
        crack_stiffness=crack_k,
        crack_curvature=crack_kappa,
        basis=jnp.eye(2 * n),
        blade_mass=jnp.sum(el.element_integral(props, 0)),
        first_moment=jnp.sum(el.element_integral(props, 1)),
        inertia=jnp.sum(el.element_integral(props, 2)),
        alpha=jnp.asarray(0.0),
        beta=jnp.asarray(0.0),
    )


def rayleigh_coefficients(omega_1, zeta_1, omega_2, zeta_2):
    """Rayleigh ``(alpha, beta)`` with ``zeta(omega) = alpha / (2 omega) + beta omega / 2`` equal
    to ``zeta_1`` at ``omega_1`` and ``zeta_2`` at ``omega_2`` (rad/s). Differentiable."""
    a = jnp.array([[0.5 / omega_1, 0.5 * omega_1], [0.5 / omega_2, 0.5 * omega_2]])
    return tuple(jnp.linalg.solve(a, jnp.array([zeta_1, zeta_2])))


def with_rayleigh_damping(ops: BladeOperators, alpha, beta) -> BladeOperators:
    """``C = alpha M + beta K`` (thesis Eq. 3.35)."""
    alpha, beta = jnp.asarray(alpha, float), jnp.asarray(beta, float)
    c = alpha * ops.mass + beta * ops.stiffness
    return eqx.tree_at(lambda o: (o.damping, o.alpha, o.beta), ops, (c, alpha, beta))


@eqx.filter_jit
def blade_fem_operators(blade, hub_radius, tip_radius, n_elements: int = 15,
                        options: StructureOptions = StructureOptions(), sampling: str = "mean"):
    """FEM operators of one intact blade straight from its stations (jit-compiled;
    ``n_elements``, ``options`` and ``sampling`` static). No damping."""
    return fem_operators(el.element_properties(blade, hub_radius, tip_radius, n_elements, sampling),
                         options)
