"""The state of the coupled rotor-blade system (a pytree: diffrax integrates it as is)."""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
from jaxtyping import Array, Float


class SystemState(eqx.Module):
    """State of the rotor-blade system.

    Attributes:
        azimuth: rotor azimuth, rad (blade 1 pointing up at 0, increasing with rotation).
        rotor_speed: rad/s.
        q, qdot: blade generalized coordinates and their rates, (B, k) (FEM nodal DOFs or
            modal coordinates of a reduced model).
        work: accumulated work of the aerodynamic and generator loads on the system, J.
        dissipation: accumulated energy dissipated by structural damping, J.
        inflow: generalized dynamic wake states, m/s, (S,) (:mod:`jaxrotor.aero.gdw`), or
            None with the steady BEMT inflow.
        These two integrals are carried along only for the energy balance (thesis ch.
        4.2.1); they do not feed back.
    """

    azimuth: Float[Array, ""]
    rotor_speed: Float[Array, ""]
    q: Float[Array, "B k"]
    qdot: Float[Array, "B k"]
    work: Float[Array, ""]
    dissipation: Float[Array, ""]
    inflow: Float[Array, " S"] | None = None

    @classmethod
    def at_rest(cls, n_blades: int, n_dof: int, rotor_speed=0.0, azimuth=0.0, inflow=None) -> SystemState:
        """Undeflected blades, rotor at ``rotor_speed`` (rad/s) and ``azimuth`` (rad);
        ``inflow``: initial GDW states (m/s, (S,)) or None (steady BEMT)."""
        z = jnp.zeros((n_blades, n_dof))
        return cls(
            azimuth=jnp.asarray(azimuth, float),
            rotor_speed=jnp.asarray(rotor_speed, float),
            q=z,
            qdot=z,
            work=jnp.asarray(0.0),
            dissipation=jnp.asarray(0.0),
            inflow=None if inflow is None else jnp.asarray(inflow, float),
        )
