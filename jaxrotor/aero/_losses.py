r"""Prandtl tip/hub losses and the Buhl high-induction (Glauert) correction.

Thesis ch. 2.1.5-2.1.6, Eqs. 2.39-2.43. The extracted thesis text loses signs and
fraction bars; the forms here are the standard ones (Moriarty & Hansen; Ning 2014) and are
checked in ``tests/aero/test_losses.py`` (continuity at the Buhl switch, $F \to 1$ away
from the ends).

??? cite "References"

    - D. Ju, "Modeling of a Wind Turbine Rotor-Blade System and its Applications", PhD
      thesis, University of Calgary, 2017, doi:10.11575/PRISM/26945.
    - P. J. Moriarty and A. C. Hansen, "AeroDyn theory manual", NREL/TP-500-36881, 2005.
    - M. L. Buhl, "A new empirical relationship between thrust coefficient and induction
      factor for the turbulent windmill state", NREL/TP-500-36834, 2005.
    - S. A. Ning, "A simple solution method for the blade element momentum equations
      with guaranteed convergence", Wind Energy 17(9), 1327-1345, 2014.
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
    r"""Prandtl tip-loss factor (thesis Eq. 2.39, with $|\sin\phi|$).

    $$F_{tip} = \frac{2}{\pi} \arccos\left(\exp\left(-\frac{B (R - r)}{2 r |\sin\phi|}\right)\right)$$

    The absolute value keeps the factor defined for negative inflow angles (reversed flow,
    propeller brake); the thesis writes $\sin\phi$.

    Args:
        radius: section radius $r$, m, any shape.
        tip_radius: $R$, m, scalar.
        inflow_angle: $\phi$, rad, broadcasts with ``radius``.
        n_blades: $B$.

    Returns:
        $F_{tip} \in [0, 1]$: 0 at the tip, $\to 1$ inboard; the broadcast shape.
    """
    s = jnp.maximum(jnp.abs(jnp.sin(inflow_angle)), _TINY_SIN)
    return _prandtl(0.5 * n_blades * (tip_radius - radius) / (radius * s))


def prandtl_hub_loss(
    radius: Float[Array, "..."],
    hub_radius: Float[Array, ""],
    inflow_angle: Float[Array, "..."],
    n_blades: int,
) -> Float[Array, "..."]:
    r"""Prandtl hub-loss factor (thesis Eq. 2.40, with $|\sin\phi|$).

    $$F_{hub} = \frac{2}{\pi} \arccos\left(\exp\left(-\frac{B (r - r_h)}{2 r_h |\sin\phi|}\right)\right)$$

    Args:
        radius: section radius $r$, m, any shape.
        hub_radius: $r_h$, m, scalar.
        inflow_angle: $\phi$, rad, broadcasts with ``radius``.
        n_blades: $B$.

    Returns:
        $F_{hub} \in [0, 1]$: 0 at the hub radius, $\to 1$ outboard; the broadcast shape.
    """
    s = jnp.maximum(jnp.abs(jnp.sin(inflow_angle)), _TINY_SIN)
    return _prandtl(0.5 * n_blades * (radius - hub_radius) / (hub_radius * s))


BUHL_SWITCH_K = 2.0 / 3.0
r"""Buhl's switch: momentum theory holds for $a \le 0.4$, i.e. $C_T \le 0.96 F$, i.e.
$k \le 2/3$ ($F k \le \frac{2}{3} F$ in :func:`axial_induction`)."""


def buhl_thrust_coefficient(a: Float[Array, "..."], loss: Float[Array, "..."]) -> Float[Array, "..."]:
    r"""Buhl's empirical local thrust coefficient for $a > 0.4$ (thesis Eq. 2.42).

    $$C_T = \frac{8}{9} + \left(4F - \frac{40}{9}\right) a + \left(\frac{50}{9} - 4F\right) a^2$$

    It meets the momentum value $C_T = 4 F a (1 - a)$ with equal value and slope at
    $a = 0.4$.

    Args:
        a: axial induction, any shape.
        loss: loss factor $F$, broadcasts with ``a``.

    Returns:
        $C_T$, the broadcast shape.

    ??? cite "References"

        - M. L. Buhl, "A new empirical relationship between thrust coefficient and
          induction factor for the turbulent windmill state", NREL/TP-500-36834, 2005.
    """
    return 8.0 / 9.0 + (4.0 * loss - 40.0 / 9.0) * a + (50.0 / 9.0 - 4.0 * loss) * a**2


def axial_induction_from_thrust(ct: Float[Array, "..."], loss: Float[Array, "..."]) -> Float[Array, "..."]:
    r"""Axial induction from a local thrust coefficient, momentum or Buhl branch.

    Thesis Eq. 2.43 (the root of Eq. 2.42) for $C_T > 0.96 F$,

    $$a = \frac{18F - 20 - 3 \sqrt{C_T (50 - 36F) + 12F (3F - 4)}}{36F - 50},$$

    and the momentum root $a = \big(1 - \sqrt{1 - C_T/F}\big) / 2$ below. Used by the
    thesis' fixed-point iteration (Fig. 2.4).

    Args:
        ct: local thrust coefficient $C_T$, any shape.
        loss: loss factor $F$, broadcasts with ``ct`` (floored at 1e-12).

    Returns:
        $a$, the broadcast shape (square roots of negative numbers taken as 0).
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
    r"""Axial induction in the windmill state from $\kappa = F k = \sigma' c_n / (4 \sin^2\phi)$.

    Momentum ($k \le 2/3$, thesis Eq. 2.44):

    $$a = \frac{k}{1 + k} = \frac{\kappa}{F + \kappa}$$

    Buhl ($k > 2/3$): $a = (g_1 - \sqrt{g_2}) / g_3$ with

    $$g_1 = 2\kappa - \left(\frac{10}{9} - F\right), \quad
    g_2 = 2\kappa - \left(\frac{4}{3} - F\right) F, \quad
    g_3 = 2\kappa - \left(\frac{25}{9} - 2F\right),$$

    which is Eq. 2.42 solved with $C_T = 4 \kappa (1 - a)^2$ (Ning 2014, Eq. 25); for
    $|g_3| \approx 0$ the limit $a = 1 - 1/(2\sqrt{g_2})$. Written in $\kappa$ so that it
    stays finite as the loss factor $F \to 0$ at the blade ends.

    Args:
        kappa: $\kappa = F k$, any shape.
        loss: loss factor $F$, broadcasts with ``kappa``.

    Returns:
        $a$, the broadcast shape.

    ??? cite "References"

        - S. A. Ning, "A simple solution method for the blade element momentum equations
          with guaranteed convergence", Wind Energy 17(9), 1327-1345, 2014.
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
