r"""The structural Jacobian approximation that makes the full FEM cheap to integrate with
a Rosenbrock-W method (:class:`jaxrotor.numerics.RosenbrockW`).

The stiffness of the full FEM is all in the blades' linear structural operators: element
modes of 1-3 kHz from $M^{-1} K$. The W-method needs $J$ only where the system is
stiff, so $J$ is, blade by blade, the Jacobian of the free structural equations
$M \ddot q + C \dot q + K(\Omega, \theta, \psi_j)\, q = 0$ (thesis Eq. 3.35 without
loads):

$$J = \begin{bmatrix} 0 & I \\ -M^{-1} K & -M^{-1} C \end{bmatrix} \quad \text{on } (q_j, \dot q_j), \qquad 0 \text{ elsewhere},$$

with $K$ the effective stiffness at the step's rotor speed, pitch and blade azimuth
(:func:`jaxrotor.structure.effective_stiffness`: elastic + centrifugal - in-plane
softening - gravity). Everything non-stiff is left explicit ($J = 0$): the aerodynamic
loads and their dependence on the blade motion, the generator torque, the rotor-speed DOF
and its coupling to the blades, the wake states. The one exception is the current lag
$e = I - I_{ref}$ of the two-way DC generator (:class:`jaxrotor.control.DCGenerator`): its
current loop $\dot e = -e/\tau - \dot I_{ref}$ has the fast pole $-1/\tau$, kept in $J$
as that scalar (exact, and so L-stable however long the step), the reference's rate left
explicit. $W = I - \gamma h J$ then reduces to one
(k, k) matrix per blade: with $W (x, v) = (a, b)$,

$$(M + \gamma h\, C + (\gamma h)^2 K)\, v = M b - \gamma h\, K a, \qquad x = a + \gamma h\, v,$$

so each step factors B small matrices (k = 60 for 15 elements) and never differentiates
the BEM.

??? cite "References"

    - D. Ju, "Modeling of a Wind Turbine Rotor-Blade System and its Applications", PhD
      thesis, University of Calgary, 2017, doi:10.11575/PRISM/26945.
    - J. Rang, L. Angermann, "New Rosenbrock W-methods of order 3 for partial
      differential algebraic equations of index 1", BIT Numerical Mathematics 45 (2005)
      761-787.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
from jaxtyping import Array, Float

from ..numerics import AbstractWJacobian, AbstractWOperator
from ..structure import blade_azimuths, effective_stiffness
from ._rotor_system import blade_pitch
from ._state import SystemState


class _StructuralW(AbstractWOperator):
    lu: tuple
    stiffness: Float[Array, "B k k"]
    damping: Float[Array, "B k k"]
    mass: Float[Array, "B k k"]
    mass_inverse: Float[Array, "B k k"]
    gamma_h: Float[Array, ""]
    current_pole: Float[Array, ""]

    def solve(self, rhs: SystemState) -> SystemState:
        gh = self.gamma_h
        b = jnp.einsum("bkl,bl->bk", self.mass, rhs.qdot) - gh * jnp.einsum("bkl,bl->bk", self.stiffness, rhs.q)
        v = jax.vmap(lambda lu, piv, x: jax.scipy.linalg.lu_solve((lu, piv), x))(*self.lu, b)
        return SystemState(azimuth=rhs.azimuth, rotor_speed=rhs.rotor_speed, q=rhs.q + gh * v, qdot=v,
                           work=rhs.work, dissipation=rhs.dissipation, inflow=rhs.inflow,
                           current_lag=None if rhs.current_lag is None
                           else rhs.current_lag / (1.0 - gh * self.current_pole),
                           control=rhs.control)

    def jacobian_product(self, v: SystemState) -> SystemState:
        force = jnp.einsum("bkl,bl->bk", self.stiffness, v.q) + jnp.einsum("bkl,bl->bk", self.damping, v.qdot)
        zero = jnp.zeros_like(v.azimuth)
        return SystemState(azimuth=zero, rotor_speed=zero, q=v.qdot,
                           qdot=-jnp.einsum("bkl,bl->bk", self.mass_inverse, force), work=zero,
                           dissipation=zero, inflow=None if v.inflow is None else jnp.zeros_like(v.inflow),
                           current_lag=None if v.current_lag is None else self.current_pole * v.current_lag,
                           control=jax.tree_util.tree_map(jnp.zeros_like, v.control))


class StructuralJacobian(AbstractWJacobian):
    """$J$ = the blades' linear structural equations (module docstring).

    For :class:`jaxrotor.numerics.RosenbrockW` with a
    :class:`jaxrotor.system.PreparedSystem` passed as the ``diffrax`` ``args``: its
    :meth:`linearise` factors the B blade matrices of the module docstring at the step's
    state.
    """

    def linearise(self, vector_field, t, y: SystemState, args, gamma_h) -> _StructuralW:
        del vector_field
        system = args
        model = system.structure
        opts = model.options
        nb = model.n_blades
        psi = blade_azimuths(y.azimuth, nb)
        theta = jnp.broadcast_to(jnp.asarray(blade_pitch(system, t, y), float), (nb,))
        stiffness = jax.vmap(lambda o, p, th: effective_stiffness(o, opts, y.rotor_speed, th, p, model.gravity))(
            model.blades, psi, theta)
        mass = model.blades.mass
        damping = model.blades.damping if opts.damping else jnp.zeros_like(mass)
        gh = jnp.asarray(gamma_h, mass.dtype)
        lu = jax.vmap(jax.scipy.linalg.lu_factor)(mass + gh * damping + gh**2 * stiffness)
        dc = system.dc_generator
        pole = -1.0 / dc.current_time_constant if dc is not None and dc.coupled else jnp.zeros(())
        return _StructuralW(lu, stiffness, damping, mass, system.mass_inverse, gh, jnp.asarray(pole, mass.dtype))
