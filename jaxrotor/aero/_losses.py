"""Prandtl tip/hub losses and the Buhl high-induction (Glauert) correction.

Thesis ch. 2.1.5-2.1.6, Eqs. 2.39-2.43. The extracted thesis text loses signs and
fraction bars; the forms here are the standard ones (Moriarty & Hansen, AeroDyn Theory
Manual, NREL/TP-500-36881, 2005; Ning, Wind Energy 17, 2014) and are checked in the
tests (continuity at the Buhl switch, F -> 1 away from the ends).
"""

from __future__ import annotations

import jax.numpy as jnp
from jaxtyping import Array, Float

#: Smallest |sin(phi)| used in the loss exponents (the exponent then is so negative that
#: the factor is exactly 1; this only avoids 0/0).
_TINY_SIN = 1e-12


def _prandtl(exponent: Float[Array, "..."]) -> Float[Array, "..."]:
    # F = 2/pi acos(exp(-f)); clip keeps acos' derivative finite at f = 0 (F = 0).
    return (2.0 / jnp.pi) * jnp.arccos(jnp.clip(jnp.exp(-exponent), 0.0, 1.0 - 1e-16))


def prandtl_tip_loss(
    radius: Float[Array, "..."],
    tip_radius: Float[Array, ""],
    inflow_angle: Float[Array, "..."],
    n_blades: int,
) -> Float[Array, "..."]:
    """Prandtl tip-loss factor (thesis Eq. 2.39, with |sin| as in MODEL_NOTES).

    F_tip = (2/pi) acos(exp(-B (R - r) / (2 r |sin(phi)|)))

    Args:
        radius: section radius r, m. tip_radius: R, m. inflow_angle: phi, rad.
        n_blades: B.

    Returns:
        F_tip in [0, 1]; 0 at the tip, -> 1 inboard.
    """
    s = jnp.maximum(jnp.abs(jnp.sin(inflow_angle)), _TINY_SIN)
    return _prandtl(0.5 * n_blades * (tip_radius - radius) / (radius * s))


def prandtl_hub_loss(
    radius: Float[Array, "..."],
    hub_radius: Float[Array, ""],
    inflow_angle: Float[Array, "..."],
    n_blades: int,
) -> Float[Array, "..."]:
    """Prandtl hub-loss factor (thesis Eq. 2.40, with |sin|).

    F_hub = (2/pi) acos(exp(-B (r - r_h) / (2 r_h |sin(phi)|)))

    Returns:
        F_hub in [0, 1]; 0 at the hub radius, -> 1 outboard.
    """
    s = jnp.maximum(jnp.abs(jnp.sin(inflow_angle)), _TINY_SIN)
    return _prandtl(0.5 * n_blades * (radius - hub_radius) / (hub_radius * s))


#: Buhl's switch: momentum theory holds for a <= 0.4, i.e. C_T <= 0.96 F, i.e. k <= 2/3.
BUHL_SWITCH_K = 2.0 / 3.0


def buhl_thrust_coefficient(a: Float[Array, "..."], loss: Float[Array, "..."]) -> Float[Array, "..."]:
    """Buhl's empirical local thrust coefficient for a > 0.4 (thesis Eq. 2.42).

    C_T = 8/9 + (4F - 40/9) a + (50/9 - 4F) a^2

    It meets the momentum value C_T = 4 F a (1 - a) with equal value and slope at a = 0.4.
    """
    return 8.0 / 9.0 + (4.0 * loss - 40.0 / 9.0) * a + (50.0 / 9.0 - 4.0 * loss) * a**2


def axial_induction_from_thrust(ct: Float[Array, "..."], loss: Float[Array, "..."]) -> Float[Array, "..."]:
    """Axial induction from a local thrust coefficient, momentum or Buhl branch.

    Thesis Eq. 2.43 (the root of Eq. 2.42) for C_T > 0.96 F,

        a = (18F - 20 - 3 sqrt(C_T (50 - 36F) + 12F (3F - 4))) / (36F - 50),

    and the momentum root a = (1 - sqrt(1 - C_T/F)) / 2 below. Used by the thesis'
    fixed-point iteration (Fig. 2.4).
    """
    f = jnp.maximum(loss, 1e-12)
    a_momentum = 0.5 * (1.0 - _safe_sqrt(1.0 - ct / f))
    a_buhl = (18.0 * f - 20.0 - 3.0 * _safe_sqrt(ct * (50.0 - 36.0 * f) + 12.0 * f * (3.0 * f - 4.0))) / (36.0 * f - 50.0)
    return jnp.where(ct > 0.96 * f, a_buhl, a_momentum)


def _safe_sqrt(x):
    """sqrt(max(x, 0)) whose derivative is 0, not inf, where x <= 0: the branch that
    ``jnp.where`` discards must not poison the gradient with 0 * inf = NaN."""
    positive = x > 0
    return jnp.where(positive, jnp.sqrt(jnp.where(positive, x, 1.0)), 0.0)


def axial_induction(kappa: Float[Array, "..."], loss: Float[Array, "..."]) -> Float[Array, "..."]:
    """Axial induction in the windmill state from kappa = F k = sigma' c_n / (4 sin^2 phi).

    Momentum (k <= 2/3):  a = k / (1 + k) = kappa / (F + kappa)        (thesis Eq. 2.44)
    Buhl (k > 2/3):       a = (g1 - sqrt(g2)) / g3 with
        g1 = 2 kappa - (10/9 - F),  g2 = 2 kappa - (4/3 - F) F,  g3 = 2 kappa - (25/9 - 2F),
    which is Eq. 2.42 solved with C_T = 4 kappa (1 - a)^2 (Ning 2014, Eq. 25); for
    |g3| ~ 0 the limit a = 1 - 1/(2 sqrt(g2)). Written in kappa so that it stays finite
    as the loss factor F -> 0 at the blade ends.
    """
    g1 = 2.0 * kappa - (10.0 / 9.0 - loss)
    g2 = jnp.maximum(2.0 * kappa - (4.0 / 3.0 - loss) * loss, 0.0)
    g3 = 2.0 * kappa - (25.0 / 9.0 - 2.0 * loss)
    small = jnp.abs(g3) < 1e-6
    sq = jnp.sqrt(jnp.where(g2 > 0, g2, 1.0))
    a_buhl = jnp.where(small, 1.0 - 0.5 / sq, (g1 - sq) / jnp.where(small, 1.0, g3))
    denom = loss + kappa
    a_mom = kappa / jnp.where(denom == 0, 1.0, denom)
    return jnp.where(kappa <= BUHL_SWITCH_K * loss, a_mom, a_buhl)
