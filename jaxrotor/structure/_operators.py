r"""Structural operators of the rotor/blade system (thesis Eqs. 3.12-3.32): the mass, stiffness,
geometric-stiffness, coupling and weight terms of one blade assembled from the element
matrices, Rayleigh damping, and the rotor model that stacks them per blade.

Frames and signs (all SI, angles in rad)
----------------------------------------
Rotating hub frame per blade: $x$ along the rotor axis, downwind (out of plane); $y$ in
the rotor plane, in the direction the blade moves (rotor speed $\Omega > 0$); $z$ radial
along the undeformed blade. Azimuth $\phi_j = \text{azimuth} + 2 \pi j / B$ of blade $j$
(0-based) is 0 with the blade pointing up (OpenFAST convention; the thesis measures it
from the horizontal, so its $\sin\phi$/$\cos\phi$ are swapped with ours). Gravity in the
hub frame: $g_z = -g \cos\phi_j$, $g_y = +g \sin\phi_j$, no out-of-plane part (no tilt, as
in the thesis; the OpenFAST deck's -5 deg tilt is ignored).

For a rotor turning clockwise seen from upwind (OpenFAST), this frame is the mirror image of
OpenFAST's right-handed hub frame: OpenFAST's ``IPDefl`` is minus our in-plane deflection.
Only physical directions enter the equations, so nothing else changes.

Blade DOFs $q = [q_f, q_e]$ are nodal (displacement, slope) pairs of the flapwise and
edgewise deflections in the *pitched, untwisted* blade frame (thesis $u^g$, frame b): at
pitch $\theta$ (positive towards feather) the flap direction is
$\cos\theta\, x + \sin\theta\, y$ and the edge direction (towards the leading edge)
$-\sin\theta\, x + \cos\theta\, y$; so

$$u_x = \cos\theta\, u_f - \sin\theta\, u_e, \qquad u_y = \sin\theta\, u_f + \cos\theta\, u_e.$$

Structural twist $\theta_t$ (positive towards feather, adds to pitch as in ElastoDyn) turns
the principal axes away from frame b and couples flap and edge stiffness (Eq. 3.15; $c$,
$s$ the cosine and sine of $\theta_t$):
$EI_{ff} = EI_f c^2 + EI_e s^2$, $EI_{ee} = EI_f s^2 + EI_e c^2$,
$EI_{fe} = (EI_f - EI_e)\, s c$.

Energies (to second order in the deflection), per blade, with $r = r_h + x$ and the
axial foreshortening $w(x) = \frac12 \int_0^x (u_f'^2 + u_e'^2)$ (Eq. 3.18; the sum is
invariant under the twist rotation, so the twist terms of Eq. 3.18 cancel):

$$T_j = \tfrac12 \dot q^T M \dot q + \tfrac12 \Omega^2 \left(A - q^T K_c q + q^T M_{yy}(\theta) q\right) + \Omega\, b(\theta)^T \dot q$$

$$V_j = \tfrac12 q^T K q + g \cos\phi_j \left(S_1 - \tfrac12 q^T K_m q\right) - g \sin\phi_j\, e_y(\theta)^T q$$

$$T_{hub} = \tfrac12 J_h \Omega^2 \qquad \text{(Eq. 3.14)}$$

with $M = \int \rho N^T N$ (Eq. 3.26), $K$ the twist-coupled bending stiffness (Eq. 3.27),
$K_c = \int F_c N'^T N'$, $F_c(x) = \int_x^L \rho r\, ds$ (centrifugal axial force per
$\Omega^2$, Eqs. 3.16-3.17, 3.19, 3.28), $K_m = \int m_{out} N'^T N'$ with
$m_{out} = \int_x^L \rho\, ds$ (gravity axial force per $g$, Eqs. 3.20, 3.29),
$M_{yy} = \int \rho\, (\partial U_y/\partial q)^T (\partial U_y/\partial q)$ the in-plane
mass, $b = \int \rho r\, \partial U_y/\partial q$ (thesis $E$, rotor-elastic mass coupling,
Eqs. 3.12-3.13, 3.30), $e_y = \int \rho\, \partial U_y/\partial q$ the in-plane weight
vector, $A = \int \rho r^2$, $S_1 = \int \rho r$.

Deviations from the extracted thesis text, checked against the standard rotating-beam
kinematics $v = \dot u + \omega \times R$:

* the thesis velocity (Eq. 3.12) omits $\omega \times u$; its square adds
  $\frac12 \Omega^2 \int \rho u_y^2$ to $T$: the in-plane (lead-lag) centrifugal softening
  $-\Omega^2 M_{yy}$ (switch ``inplane_softening``; ``False`` reproduces the thesis, whose
  edge terms equal the flap terms);
* the thesis puts the twist angle into the rotor-coupling and gravity factors
  ($\sin\theta \cos\theta_t - \cos\theta \sin\theta_t$, Eqs. 3.26, 3.29) while its
  stiffness (Eq. 3.15) treats the DOFs as frame-b deflections; with DOFs in frame b,
  consistent kinematics give pitch only (default).
  ``StructureOptions.coupling_twist_sign = -1`` reproduces the thesis' factors;
* the centrifugal term is kinetic (it depends on $\Omega = d(\text{azimuth})/dt$), which
  is what makes the thesis' $M_{rr} = J_h + A - q^T B q$ and
  $N_r = -2 \Omega\, q^T B \dot q$ (Eq. 3.30); we derive both from $T$, so the equations
  conserve $T + V$ exactly;
* pitch is a prescribed parameter: pitch-rate terms are not included.

The generic :class:`BladeOperators` holds these matrices in any generalized coordinates:
the FEM nodal DOFs, or the modal coordinates of a reduced model
(:func:`jaxrotor.structure.modal_reduction`, :func:`jaxrotor.structure.assumed_mode_model`).

??? cite "References"

    - D. Ju, "Modeling of a Wind Turbine Rotor-Blade System and its Applications", PhD
      thesis, University of Calgary, 2017, doi:10.11575/PRISM/26945.
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
from jaxtyping import Array, Float

from .. import _validate as check
from . import elements as el


class StructureOptions(eqx.Module):
    r"""Switches for every term of the thesis energy expressions (all static).

    Attributes:
        twist_coupling: flap-edge stiffness coupling by structural twist (Eq. 3.15).
        centrifugal_stiffening: axial centrifugal force geometric stiffness (Eqs. 3.16-3.19).
        inplane_softening: the $-\Omega^2 M_{yy}$ in-plane term that the thesis omits.
        gravity: gravity loads (in-plane weight, rotor torque) (Eq. 3.20).
        gravity_stiffness: geometric stiffness of the gravity axial force (Eq. 3.20).
        rotor_coupling: rotor-elastic coupling: the mass coupling $b$, the
            deflection-dependent rotor inertia and the nonlinear terms of Eq. 3.30 (thesis:
            off for FAST comparisons).
        damping: Rayleigh damping (Eq. 3.35).
        coupling_twist_sign: 0 (default): the in-plane projection of the DOFs in the rotor
            coupling and gravity-load vectors uses the pitch only (consistent kinematics for
            DOFs in the pitched frame). -1: the thesis' Eqs. 3.26/3.29 as extracted, angle
            pitch - twist ($\sin\theta \cos\theta_t - \cos\theta \sin\theta_t$); +1: angle
            pitch + twist. $M_{yy}$ always uses the pitch only. Any choice keeps the
            equations Lagrangian (energy-consistent). Checked (one of -1, 0, 1) when the
            operators are built (:func:`fem_operators`).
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
        coupling and gravity projections (its Eqs. 3.26, 3.29).

        Args:
            **kw: other switches (they override these two as well).

        Returns:
            The :class:`StructureOptions`.
        """
        kw = {"inplane_softening": False, "coupling_twist_sign": -1, **kw}
        return cls(**kw)


class BladeOperators(eqx.Module):
    r"""Structural operators of one blade in generalized coordinates $q$ (size k).

    For the FEM, $q = [q_f, q_e]$ (k = 4 m, nodal DOFs, root clamped); for a reduced model,
    modal coordinates with $q_{fem}$ = ``basis @ q``. Units: kg, N/m, kg m (per unit of
    $q$). The symbols are those of the module docstring.

    Attributes:
        mass: $M$, shape (k, k).
        mass_ff: the part of $M$ from flap x flap DOFs, shape (k, k).
        mass_ee: the part of $M$ from edge x edge DOFs, shape (k, k).
        mass_fe: the part of $M$ from flap x edge DOFs, shape (k, k)
            ($M$ = ``mass_ff + mass_ee + mass_fe + mass_fe^T``).
        stiffness: elastic $K$, shape (k, k) (twist-coupled when the switch is on).
        centrifugal: $K_c$, per (rad/s)^2, shape (k, k).
        gravity_geometric: $K_m$, per m/s^2, shape (k, k).
        damping: Rayleigh $C$, shape (k, k).
        coupling_f: the $\sin(\text{pitch})$ part of the coupling vector $b$, kg m, shape
            (k,); with ``coupling_twist_sign = 0``, $\int \rho r N$ on the flap DOFs.
        coupling_e: the $\cos(\text{pitch})$ part of $b$, kg m, shape (k,); with
            ``coupling_twist_sign = 0``, $\int \rho r N$ on the edge DOFs.
        weight_f: the $\sin(\text{pitch})$ part of the in-plane weight vector $e_y$
            ($\int \rho N$), kg, shape (k,).
        weight_e: the $\cos(\text{pitch})$ part of $e_y$, kg, shape (k,).
        shape_mass_f: $\int \rho\, \partial u_f/\partial q\, dx$, the mass-weighted flap
            deflection (pitch only, whatever ``coupling_twist_sign``), kg, shape (k,): the
            root-moment force summation (:func:`jaxrotor.structure.root_moments`).
        shape_mass_e: $\int \rho\, \partial u_e/\partial q\, dx$, kg, shape (k,).
        shape_first_f: $\int \rho\, r\, \partial u_f/\partial q\, dx$ ($r$ from the rotor
            apex), kg m, shape (k,).
        shape_first_e: $\int \rho\, r\, \partial u_e/\partial q\, dx$, kg m, shape (k,).
        tip_f: tip flap displacement per unit $q$, shape (k,).
        tip_e: tip edge displacement per unit $q$, shape (k,).
        crack_stiffness: stiffness change of an open crack, shape (k, k).
        crack_curvature: the map from $q$ to the cracked element's mean principal flap
            curvature, 1/m, shape (k,).
        basis: map to FEM DOFs (identity for the FEM), shape (4 m, k).
        blade_mass: $\int \rho$ over the blade, kg.
        first_moment: $\int \rho r$ about the rotor apex, kg m.
        inertia: $\int \rho r^2$ about the rotor apex, kg m^2.
        alpha: Rayleigh mass coefficient, 1/s.
        beta: Rayleigh stiffness coefficient, s.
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
    shape_mass_f: Float[Array, " k"]
    shape_mass_e: Float[Array, " k"]
    shape_first_f: Float[Array, " k"]
    shape_first_e: Float[Array, " k"]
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
        r"""The operators in the coordinates $q = \Phi p$ (Ritz projection).

        Args:
            phi: $\Phi$, shape (k, k').

        Returns:
            The projected :class:`BladeOperators` (size k'); the integrals and Rayleigh
            coefficients are kept.
        """
        mat = lambda a: phi.T @ a @ phi
        vec = lambda v: phi.T @ v
        return BladeOperators(
            mass=mat(self.mass), mass_ff=mat(self.mass_ff), mass_ee=mat(self.mass_ee),
            mass_fe=mat(self.mass_fe), stiffness=mat(self.stiffness),
            centrifugal=mat(self.centrifugal), gravity_geometric=mat(self.gravity_geometric),
            damping=mat(self.damping), coupling_f=vec(self.coupling_f),
            coupling_e=vec(self.coupling_e), weight_f=vec(self.weight_f),
            weight_e=vec(self.weight_e), shape_mass_f=vec(self.shape_mass_f), shape_mass_e=vec(self.shape_mass_e),
            shape_first_f=vec(self.shape_first_f), shape_first_e=vec(self.shape_first_e),
            tip_f=vec(self.tip_f), tip_e=vec(self.tip_e), crack_stiffness=mat(self.crack_stiffness), crack_curvature=vec(self.crack_curvature),
            basis=self.basis @ phi, blade_mass=self.blade_mass, first_moment=self.first_moment,
            inertia=self.inertia, alpha=self.alpha, beta=self.beta,
        )

    # -- pitch-dependent combinations ------------------------------------------------------
    def inplane_mass(self, pitch):
        r"""The in-plane mass,
        $M_{yy}(\theta) = \int \rho\, (\partial U_y/\partial q)^T (\partial U_y/\partial q)$.

        Args:
            pitch: $\theta$, rad.

        Returns:
            $M_{yy}$, kg, shape (k, k).
        """
        s, c = jnp.sin(pitch), jnp.cos(pitch)
        return s**2 * self.mass_ff + c**2 * self.mass_ee + s * c * (self.mass_fe + self.mass_fe.T)

    def inplane_coupling(self, pitch):
        r"""The rotor-elastic coupling $b(\theta) = \int \rho r\, \partial U_y/\partial q$ (thesis $M_{rq}$).

        Args:
            pitch: $\theta$, rad.

        Returns:
            $b$, kg m, shape (k,).
        """
        return jnp.sin(pitch) * self.coupling_f + jnp.cos(pitch) * self.coupling_e

    def inplane_weight(self, pitch):
        r"""The in-plane weight vector $e_y(\theta) = \int \rho\, \partial U_y/\partial q$.

        Args:
            pitch: $\theta$, rad.

        Returns:
            $e_y$, kg, shape (k,).
        """
        return jnp.sin(pitch) * self.weight_f + jnp.cos(pitch) * self.weight_e


def _crack_factor(kappa, smoothing):
    if smoothing > 0:
        return jax.nn.sigmoid(kappa / smoothing)
    return jnp.where(kappa > 0, 1.0, 0.0)


def effective_stiffness(ops: BladeOperators, options: StructureOptions, rotor_speed, pitch,
                        azimuth=0.0, gravity=9.80665, q=None, crack_smoothing: float = 0.0,
                        crack_open=None):
    r"""Linearised stiffness of one blade at fixed rotor speed, pitch and azimuth.

    $$K_{eff} = K + \Omega^2 (K_c - M_{yy}) - g \cos\phi\, K_m \;[+\, K_{crack}]$$

    (each term behind its switch). The crack term is added when its element is in tension:
    with ``q`` given, from the curvature sign (bilinear stiffness); else when ``crack_open``
    is True.

    Args:
        ops: the blade's operators.
        options: the switches.
        rotor_speed: $\Omega$, rad/s.
        pitch: rad.
        azimuth: $\phi$, rad (0: blade up).
        gravity: $g$, m/s^2.
        q: the blade coordinates, shape (k,), for the crack's state (None: see
            ``crack_open``).
        crack_smoothing: curvature scale of the smoothed crack switch, 1/m (0: sharp).
        crack_open: with ``q`` None, ``True`` adds the open-crack stiffness.

    Returns:
        $K_{eff}$, shape (k, k).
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
        elements: :class:`~jaxrotor.structure.ElementProperties` per blade (leading axis
            B), for the load projection and shape functions.
        hub_inertia: kg m^2 (rotor-side; add the generator inertia referred to the low-speed
            shaft for a rigid drivetrain).
        gravity: gravitational acceleration, m/s^2.
        options: :class:`StructureOptions` (static).
        n_blades: B (static).
        crack_smoothing: curvature scale of the smoothed bilinear crack switch, 1/m (0:
            sharp), static.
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
        """The same operators with other switches.

        Twist coupling is built into the stiffness: rebuild the model to change it.

        Args:
            options: the new switches.

        Returns:
            The :class:`RotorModel`.
        """
        import dataclasses

        return dataclasses.replace(self, options=options)

    def blade(self, j: int) -> BladeOperators:
        """The operators of one blade.

        Args:
            j: the blade, 0-based.

        Returns:
            Its :class:`BladeOperators`.
        """
        return jax.tree_util.tree_map(lambda a: a[j], self.blades)


def per_blade(x, nb):
    """One value per blade.

    Args:
        x: a scalar or shape (B,), e.g. the pitch.
        nb: the number of blades B.

    Returns:
        ``x`` broadcast to shape (B,).
    """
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

    Rayleigh coefficients are left at zero; see :func:`with_rayleigh_damping`.

    Args:
        props: element properties.
        options: switches (twist coupling is applied here).
        crack: ``None`` or ``(element, fraction, side)``: the open crack lowers the element's
            principal flap stiffness by ``fraction``; ``side = +1`` opens under positive
            (downwind-bending) curvature. See :class:`jaxrotor.structure.BilinearCrack`.

    Returns:
        The :class:`BladeOperators` in the FEM nodal DOFs.

    Raises:
        InputError: ``options.coupling_twist_sign`` is not one of -1, 0, 1.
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
    check.one_of("StructureOptions.coupling_twist_sign", sgn, (-1, 0, 1))
    plain = {p: (jnp.concatenate([asm(el.element_weighted_shape(props, p)), z]),
                 jnp.concatenate([z, asm(el.element_weighted_shape(props, p))])) for p in (0, 1)}
    if sgn == 0:
        vecs = plain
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
        shape_mass_f=plain[0][0],
        shape_mass_e=plain[0][1],
        shape_first_f=plain[1][0],
        shape_first_e=plain[1][1],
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
    r"""Rayleigh coefficients matching two damping ratios.

    $\zeta(\omega) = \alpha / (2 \omega) + \beta \omega / 2$ equals $\zeta_1$ at $\omega_1$
    and $\zeta_2$ at $\omega_2$. Differentiable.

    Args:
        omega_1: first natural frequency, rad/s.
        zeta_1: damping ratio at ``omega_1``.
        omega_2: second natural frequency, rad/s.
        zeta_2: damping ratio at ``omega_2``.

    Returns:
        ``(alpha, beta)``, 1/s and s.
    """
    a = jnp.array([[0.5 / omega_1, 0.5 * omega_1], [0.5 / omega_2, 0.5 * omega_2]])
    return tuple(jnp.linalg.solve(a, jnp.array([zeta_1, zeta_2])))


def with_rayleigh_damping(ops: BladeOperators, alpha, beta) -> BladeOperators:
    r"""Rayleigh damping $C = \alpha M + \beta K$ (thesis Eq. 3.35).

    Args:
        ops: the blade's operators.
        alpha: mass coefficient, 1/s.
        beta: stiffness coefficient, s.

    Returns:
        The operators with ``damping``, ``alpha`` and ``beta`` set.
    """
    alpha, beta = jnp.asarray(alpha, float), jnp.asarray(beta, float)
    c = alpha * ops.mass + beta * ops.stiffness
    return eqx.tree_at(lambda o: (o.damping, o.alpha, o.beta), ops, (c, alpha, beta))


@eqx.filter_jit
def blade_fem_operators(blade, hub_radius, tip_radius, n_elements: int = 15,
                        options: StructureOptions = StructureOptions(), sampling: str = "mean"):
    """FEM operators of one intact blade straight from its stations. No damping.

    Jit-compiled; ``n_elements``, ``options`` and ``sampling`` are static.

    Args:
        blade: :class:`jaxrotor.StructuralBlade`.
        hub_radius: m.
        tip_radius: m.
        n_elements: number of equal elements.
        options: the switches.
        sampling: element property sampling (:func:`jaxrotor.structure.element_properties`).

    Returns:
        The :class:`BladeOperators` (:func:`fem_operators`).
    """
    return fem_operators(el.element_properties(blade, hub_radius, tip_radius, n_elements, sampling),
                         options)


def point_mass_operators(ops: BladeOperators, props: el.ElementProperties, mass, radius,
                         options: StructureOptions = StructureOptions()) -> BladeOperators:
    r"""The FEM operators of one blade with a concentrated mass added at a radius.

    A point mass $m$ at $r_m$ (from the rotor apex; $x_m = r_m - r_h$ along the blade)
    adds, with $n = N(x_m)$ the Hermite row of one bending direction at $x_m$
    (:func:`jaxrotor.structure.element_shape_at`) and $G(x_m) = \int_0^{x_m} N'^T N'\, dx$,
    exactly the terms that a density $m\, \delta(x - x_m)$ gives in every energy integral
    of the module docstring:

    $$\Delta M = m\, n^T n \text{ (flap and edge)}, \quad \Delta K_c = m\, r_m\, G(x_m), \quad
    \Delta K_m = m\, G(x_m), \quad \Delta b = m\, r_m\, \partial U_y/\partial q\,(x_m), \quad
    \Delta e_y = m\, \partial U_y/\partial q\,(x_m),$$

    (likewise the root-moment vectors: ``shape_mass_*`` $+\, m\, n$, ``shape_first_*``
    $+\, m\, r_m\, n$ on the flap and edge DOFs), $\Delta A = m r_m^2$,
    $\Delta S_1 = m r_m$ and the blade mass $+m$: the centrifugal ($m \Omega^2 r_m$) and
    gravity ($m g$) axial forces act on every section inboard of the mass. $G$ is
    integrated exactly (6-point Gauss on the covered part of each element; the integrand
    is a quartic). Everything is smooth in $m$ and piecewise polynomial and
    $C^1$ in $r_m$ (the Hermite shapes are $C^1$), so gradients in both are exact.

    Args:
        ops: the blade's FEM operators (:func:`fem_operators`, nodal DOFs; before the
            Rayleigh damping is formed).
        props: the blade's element properties.
        mass: $m$, kg (0: no change).
        radius: $r_m$, m from the rotor apex, in [hub radius, tip radius] (not checked
            here: see :class:`jaxrotor.structure.PointMass`).
        options: the switches (``coupling_twist_sign``: the twist at $x_m$ enters the
            coupling and weight vectors as in :func:`fem_operators`).

    Returns:
        The changed :class:`BladeOperators`.
    """
    m_el = props.n_elements
    l = props.element_length
    mass = jnp.asarray(mass, float)
    radius = jnp.asarray(radius, float)
    x = radius - props.hub_radius
    # the Hermite row at x (one direction, root DOFs dropped), as element_shape_at does
    e = jnp.clip(jnp.floor(x / l).astype(int), 0, m_el - 1)
    xi = x / l - e
    nloc, _, _ = el.hermite(xi, l)
    n = jnp.zeros((2 * (m_el + 1),)).at[2 * e + jnp.arange(4)].add(nloc)[2:]
    # G(x) = int_0^x N'^T N': on element k the covered fraction f_k of its length
    f = jnp.clip((x - jnp.arange(m_el) * l) / l, 0.0, 1.0)  # (m,)
    _, dn, _ = el.hermite(f[:, None] * el.GAUSS_XI[None, :], l)  # (m, K, 4)
    g_el = l * f[:, None, None] * jnp.einsum("k,mki,mkj->mij", el.GAUSS_W, dn, dn)
    g = el.assemble(g_el, m_el)
    z = jnp.zeros_like(n)
    sgn = options.coupling_twist_sign
    if sgn == 0:
        dir_f, dir_e = jnp.concatenate([n, z]), jnp.concatenate([z, n])
    else:
        tw = props.twist[e, 0] + (props.twist[e, 1] - props.twist[e, 0]) * xi
        a = sgn * tw
        dir_f = jnp.concatenate([jnp.cos(a) * n, -jnp.sin(a) * n])
        dir_e = jnp.concatenate([jnp.sin(a) * n, jnp.cos(a) * n])
    plain_f, plain_e = jnp.concatenate([n, z]), jnp.concatenate([z, n])
    nn = mass * jnp.outer(n, n)
    zz = jnp.zeros_like(nn)
    d_mass = _two_direction(nn, nn)
    return eqx.tree_at(
        lambda o: (o.mass, o.mass_ff, o.mass_ee, o.centrifugal, o.gravity_geometric, o.coupling_f,
                   o.coupling_e, o.weight_f, o.weight_e, o.shape_mass_f, o.shape_mass_e, o.shape_first_f,
                   o.shape_first_e, o.blade_mass, o.first_moment, o.inertia),
        ops,
        (ops.mass + d_mass, ops.mass_ff + _two_direction(nn, zz), ops.mass_ee + _two_direction(zz, nn),
         ops.centrifugal + _two_direction(mass * radius * g, mass * radius * g),
         ops.gravity_geometric + _two_direction(mass * g, mass * g),
         ops.coupling_f + mass * radius * dir_f, ops.coupling_e + mass * radius * dir_e,
         ops.weight_f + mass * dir_f, ops.weight_e + mass * dir_e,
         ops.shape_mass_f + mass * plain_f, ops.shape_mass_e + mass * plain_e,
         ops.shape_first_f + mass * radius * plain_f, ops.shape_first_e + mass * radius * plain_e,
         ops.blade_mass + mass, ops.first_moment + mass * radius, ops.inertia + mass * radius**2),
    )
