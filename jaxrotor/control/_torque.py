"""Generator torque of ServoDyn's simple variable-speed controller (``VSContrl = 1``).

OpenFAST ServoDyn, subroutine ``CalculateTorque`` (high-speed shaft, SI units):

    omega_sync = omega_rated / (1 + slip)                  synchronous speed of region 2 1/2
    slope      = T_rated / (omega_rated - omega_sync)
    omega_tr   = (slope - sqrt(slope (slope - 4 k omega_sync))) / (2 k)   (omega_sync if k = 0)

    T = T_rated                          omega >= omega_rated          (region 3)
    T = k omega^2                        omega <  omega_tr             (region 2)
    T = slope (omega - omega_sync)       otherwise                     (region 2 1/2)

``omega_tr`` is where the region-2 parabola meets the region-2 1/2 line, so T is continuous.
Below zero speed the parabola is continued as ``k omega |omega|`` (a motoring generator
opposes reverse rotation too), so that start-up from rest and reverse flow stay smooth.
"""

from __future__ import annotations

import jax.numpy as jnp
from jaxtyping import Array, Float

from ..turbine import TorqueController


def generator_torque(controller: TorqueController, generator_speed: Float[Array, "..."]) -> Float[Array, "..."]:
    """Generator torque on the high-speed shaft, N m, at ``generator_speed`` (rad/s).

    Args:
        controller: the torque law (ServoDyn ``VS_*`` constants, in SI).
        generator_speed: high-speed-shaft speed, rad/s (gearbox ratio x rotor speed).
    """
    k = controller.region2_gain
    w_rated = controller.rated_generator_speed
    t_rated = controller.rated_generator_torque
    w_sync = w_rated / (1.0 + controller.slip)
    slope = t_rated / (w_rated - w_sync)
    k_safe = jnp.where(k > 0, k, 1.0)
    w_tr = jnp.where(k > 0, (slope - jnp.sqrt(slope * (slope - 4.0 * k * w_sync))) / (2.0 * k_safe), w_sync)
    w = generator_speed
    region2 = k * w * jnp.abs(w)
    region25 = slope * (w - w_sync)
    return jnp.where(w >= w_rated, t_rated, jnp.where(w < w_tr, region2, region25))
