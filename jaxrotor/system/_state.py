"""The state of the coupled rotor-blade system (a pytree: diffrax integrates it as is)."""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
from jaxtyping import Array, Float

from ..control import ControllerState


class SystemState(eqx.Module):
    r"""State of the rotor-blade system.

    The two energy integrals ``work`` and ``dissipation`` are carried along only for the
    energy balance (thesis ch. 4.2.1); they do not feed back.

    Attributes:
        azimuth: rotor azimuth, rad (blade 1 pointing up at 0, increasing with rotation).
        rotor_speed: rotor speed, rad/s.
        q: blade generalized coordinates, shape (B, k) (FEM nodal DOFs or modal
            coordinates of a reduced model).
        qdot: their rates, shape (B, k).
        work: accumulated work of the aerodynamic and generator loads on the system, J.
        dissipation: accumulated energy dissipated by structural damping, J.
        inflow: generalized dynamic wake states, m/s, shape (S,) (:mod:`jaxrotor.aero.gdw`),
            or None with the steady BEMT inflow.
        current_lag: the two-way DC generator's current lag behind its reference,
            $I - I_{ref}$, A (:class:`jaxrotor.control.DCGenerator` with
            ``coupled=True``; the current itself is $I_{ref}(\omega) + $ this, a state
            whose size is the lag rather than the ~1 kA current, so that the step control's
            relative tolerance does not let the current wander by its ~0.1 %), or None
            without the two-way generator model.
        control: the closed-loop controller's states (filtered generator speed, PI
            integral, actuated pitch: :class:`jaxrotor.control.ControllerState`), or None
            without a controller (the pitch schedule's pitch).
    """

    azimuth: Float[Array, ""]
    rotor_speed: Float[Array, ""]
    q: Float[Array, "B k"]
    qdot: Float[Array, "B k"]
    work: Float[Array, ""]
    dissipation: Float[Array, ""]
    inflow: Float[Array, " S"] | None = None
    current_lag: Float[Array, ""] | None = None
    control: ControllerState | None = None

    @classmethod
    def at_rest(cls, n_blades: int, n_dof: int, rotor_speed=0.0, azimuth=0.0, inflow=None,
                current_lag=None, control=None) -> SystemState:
        """A state with undeflected blades at rest relative to the rotor.

        Args:
            n_blades: B.
            n_dof: coordinates per blade k.
            rotor_speed: rad/s.
            azimuth: rad.
            inflow: initial GDW states, m/s, shape (S,), or None (steady BEMT).
            current_lag: the DC generator's initial current lag $I - I_{ref}$, A, or None
                (no two-way generator).
            control: the controller's initial :class:`jaxrotor.control.ControllerState`, or
                None (no controller).

        Returns:
            The :class:`SystemState`, zero work and dissipation.
        """
        z = jnp.zeros((n_blades, n_dof))
        return cls(
            azimuth=jnp.asarray(azimuth, float),
            rotor_speed=jnp.asarray(rotor_speed, float),
            q=z,
            qdot=z,
            work=jnp.asarray(0.0),
            dissipation=jnp.asarray(0.0),
            inflow=None if inflow is None else jnp.asarray(inflow, float),
            current_lag=None if current_lag is None else jnp.asarray(current_lag, float),
            control=control,
        )
