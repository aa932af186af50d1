r"""Generator torque of ServoDyn's simple variable-speed controller (``VSContrl = 1``).

OpenFAST ServoDyn, subroutine ``CalculateTorque`` (high-speed shaft, SI units; $k$ the
region-2 gain, $s$ the slip):

$$\omega_{sync} = \frac{\omega_{rated}}{1 + s} \quad \text{(synchronous speed of region 2 1/2)},
\qquad m = \frac{T_{rated}}{\omega_{rated} - \omega_{sync}},$$

$$\omega_{tr} = \frac{m - \sqrt{m (m - 4 k \omega_{sync})}}{2 k} \quad (\omega_{sync} \text{ if } k = 0),$$

$$T = \begin{cases}
T_{rated} & \omega \ge \omega_{rated} \quad \text{(region 3)} \\
k \omega^2 & \omega < \omega_{tr} \quad \text{(region 2)} \\
m (\omega - \omega_{sync}) & \text{otherwise} \quad \text{(region 2 1/2)}
\end{cases}$$

$\omega_{tr}$ is where the region-2 parabola meets the region-2 1/2 line, so $T$ is
continuous. Below zero speed the parabola is continued as $k \omega |\omega|$ (a motoring
generator opposes reverse rotation too), so that start-up from rest and reverse flow stay
smooth.
"""

from __future__ import annotations

import jax.numpy as jnp
from jaxtyping import Array, Float

from ..turbine import TorqueController


def generator_torque(controller: TorqueController, generator_speed: Float[Array, "..."]) -> Float[Array, "..."]:
    """Generator torque on the high-speed shaft (module docstring).

    Args:
        controller: the torque law (ServoDyn ``VS_*`` constants, in SI).
        generator_speed: high-speed-shaft speed, rad/s (gearbox ratio x rotor speed), any
            shape.

    Returns:
        The generator torque, N m, shape of ``generator_speed``.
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
