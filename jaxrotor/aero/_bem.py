r"""Steady blade element momentum theory at the blade sections (thesis ch. 2.1).

For each section, given the local relative inflow (axial $v_x$ through the rotor, positive
downwind; tangential $v_y$ from the blade's rotation, positive for normal rotation), solve
for the axial and tangential induction $a$, $a'$ and the inflow angle $\phi$:

$$\tan\phi = \frac{v_x (1 - a)}{v_y (1 + a')} \qquad \text{(thesis Eq. 2.25/2.26)}$$

with the blade-element loads balancing the annular momentum, including the Prandtl tip and
hub losses and Buhl's high-induction correction (Eqs. 2.39-2.47). $v_x$ and $v_y$ are
the *total* relative velocity (wind, shear, turbulence, blade motion): the induction
factors multiply the whole of them, as in AeroDyn 15 and CCBlade. Thesis Eq. 2.26 applies
the induction to the wind part only and adds the blade velocities afterwards; the two
differ by $a V_{op}$ (and $a' V_{ip}$), second order in small blade motion.

Three solvers:

* :class:`InflowAngleBracket` (default): Ning's (2014) one-equation residual in $\phi$,
  bracketed in $(0, \pi/2]$, $[-\pi/4, 0)$ (propeller brake) or $[\pi/2, \pi)$ and solved
  by Chandrupatla's method: guaranteed convergence.
* :class:`InflowAngleTable`: the bracket's root by Newton's method from a root tabulated
  over the geometric inflow angle and the pitch, the bracket where that cannot be trusted
  (the time simulations' default: many solves of the same sections).
* :class:`FixedPointInduction`: the thesis' iteration on $(a, a')$ (Fig. 2.4), not
  guaranteed to converge (an optional relaxation factor helps).

Gradients through every solve use the implicit function theorem (``optimistix``
``ImplicitAdjoint``; the table's last Newton step), not unrolled iterations.

Sign handling. The residual is written for $v_x \ge 0$, $v_y \ge 0$. Other quadrants
(reversed flow, a rotor turning backwards) are mapped onto it by mirroring: with
$s_x = \operatorname{sign}(v_x)$, $s_y = \operatorname{sign}(v_y)$ the mirrored section
sees $|v_x|, |v_y|$, the inflow angle $\phi'$ with
$\phi = \operatorname{atan2}(s_x \sin\phi', s_y \cos\phi')$, and a mirrored polar
$c_l' = s_x s_y c_l$, $c_d' = c_d$; the momentum balance is then the standard one. The
residual is multiplied through by $v_y$ and by the loss factor $F$:

$$R(\phi) = \frac{v_y F \sin\phi}{1 - a} - v_x \cos\phi\, (F - F k') \qquad \text{(windmill, } \phi > 0\text{)}$$

$$R(\phi) = v_y \sin\phi\, (F - F k) - v_x \cos\phi\, (F - F k') \qquad \text{(propeller brake, } \phi < 0\text{)}$$

with $F k = \sigma' c_n / (4 \sin^2\phi)$, $F k' = \sigma' c_t / (4 \sin\phi \cos\phi)$
(Ning 2014, Eqs. 20-28, times $F v_y$). Both branches are continuous (no poles) on
their open intervals $(0, \pi)$ and $(-\pi, 0)$ and stay finite where $F \to 0$ or
$v_y = 0$.

Parked, idling and hovering sections. Where the rotation is slow ($v_y \to 0$) the
tangential induction $a' = k' / (1 - k')$ of the solution diverges while the swirl
velocity $v = a' v_y$ stays finite (the root tends to $k' = 1$, the locked-rotor state
of CCBlade.jl); without wind ($v_x \to 0$, a hovering rotor) $a = k / (1 + k)$ diverges
while $u = a v_x$ stays finite. So the solution is carried by the *induced velocities*:
at the root, $W$ follows from whichever of $W \sin\phi = v_x (1 - a)$ and
$W \cos\phi = v_y (1 + a')$ is well conditioned, and $u = v_x - W \sin\phi$,
$v = W \cos\phi - v_y$; the factors are reported as $a = u / v_x$, $a' = v / v_y$ (0
where that speed is exactly 0, where they are undefined). The loads are then continuous
through $\Omega = 0$ (parked, start-up and a rotor turning backwards are one regime).

Which root. The BEM equations can have several roots. The one taken is the root nearest
the geometric inflow angle $\phi_0 = \operatorname{atan2}(v_x, v_y)$ (the solution with
the least induction): the residual is scanned on a grid common to every section over
$(0, \pi)$, mirror symmetric about $\pi/2$, with the section's own $\phi_0$ as one more
node, and on the propeller-brake interval $[-\pi/4, 0)$, and the sign change whose secant
estimate of the root lies nearest $\phi_0$ is refined. For a turning rotor in wind this is
CCBlade's and AeroDyn's root (the search from the low end of $(0, \pi/2]$) wherever the
root is unique; near $\Omega = 0$ it is the only choice that is the same seen from either
sense of rotation (the grid is its own mirror image about $\phi_0 = \pi/2$), hence
continuous, and it never picks the far roots next to the poles of
$a$ and $a'$ (an example: 25 m/s, 0.001 rpm, pitch 84.74 deg, where the far root at
$\phi = -5.45$ deg has $a = 16.9$, $a' = 7.8 \times 10^6$, $W = 4172$ m/s).

Physical validity. A root counts as a solution (``status == SectionStatus.successful``,
``converged``) only if its induced velocity is at most :data:`INDUCED_VELOCITY_LIMIT`
times the undisturbed relative speed $W_0 = |(v_x, v_y)|$ in each component. Momentum
theory with Buhl's correction gives at most $|u| = v_x$ ($a \to 1$) in the windmill and
turbulent-wake states; the hover and locked-rotor limits give induced velocities of a few
to a few tens of per cent of $W_0$; twice $W_0$ admits those and the propeller-brake
branch up to $a = 2$ and bounds every load by $(1 + 2\sqrt{2})^2 \approx 15$ times its
no-induction value (measured over the $10^4$-point operating envelope: every section load
below 0.96 times $\frac{1}{2}\rho W_0^2 c \max|c|$, ``tests/aero/test_bem_regimes.py``). A section without a valid root gets the geometric
inflow angle, zero induction and a status that says why (:class:`SectionStatus`).

??? cite "References"

    - D. Ju, "Modeling of a Wind Turbine Rotor-Blade System and its Applications", PhD
      thesis, University of Calgary, 2017, doi:10.11575/PRISM/26945.
    - S. A. Ning, "A simple solution method for the blade element momentum equations
      with guaranteed convergence", Wind Energy 17(9), 1327-1345, 2014.
    - A. Ning, "Using blade element momentum methods with gradient-based design
      optimization", Structural and Multidisciplinary Optimization 64, 994-1014, 2021
      (CCBlade.jl: the hover and locked-rotor cases).
    - M. L. Buhl, "A new empirical relationship between thrust coefficient and induction
      factor for the turbulent windmill state", NREL/TP-500-36834, 2005.
    - P. J. Moriarty and A. C. Hansen, "AeroDyn theory manual", NREL/TP-500-36881, 2005.
    - T. R. Chandrupatla, "A new hybrid quadratic/bisection algorithm for finding the zero
      of a nonlinear function without using derivatives", Advances in Engineering
      Software 28 (1997) 145-149.
"""

from __future__ import annotations

import abc
import dataclasses
import enum
import hashlib
import warnings

import equinox as eqx
import jax
import jax.numpy as jnp
import lineax as lx
import numpy as np
import optimistix as optx
from jaxtyping import Array, Bool, Float, Int

from .._validate import is_concrete, one_of, positive
from ..errors import InputError, PerformanceWarning
from ..numerics import Chandrupatla, first_point
from ..turbine import PolarTable, Turbine
from ._losses import BUHL_SWITCH_K, axial_induction, axial_induction_from_thrust, prandtl_hub_loss, prandtl_tip_loss

#: The treatments of blade nodes on the hub or tip radius, ``BEMOptions.end_nodes``.
END_NODES = ("ccblade", "aerodyn")
_EPS_PHI = 1e-6  # rad: bracket ends stay this far from phi = 0 and phi = pi (Ning 2014)
_TINY = 1e-300

#: A root is a physical solution only if each component of its induced velocity is at most
#: this many times the undisturbed relative speed ``|(vx, vy)|`` (module docstring).
INDUCED_VELOCITY_LIMIT = 2.0


class SectionStatus(enum.IntEnum):
    """Outcome of the induction solve at one section.

    ``SectionSolution.status`` holds these codes as an int array;
    ``SectionStatus(code).message`` says what happened. Every status but ``successful``
    comes with zero induction (the geometric inflow angle), except ``non_finite_input``,
    whose outputs are NaN.

    Attributes:
        successful: solved (a root that is a physical solution).
        no_solution: the BEM residual has no root: zero induction used.
        inadmissible: the only root needs an induced velocity above
            :data:`INDUCED_VELOCITY_LIMIT` times the undisturbed relative speed: zero
            induction used.
        max_steps: the iterative solve did not converge within ``max_steps``: zero
            induction used.
        non_finite_input: a non-finite inflow velocity or pitch: outputs are NaN.
    """

    successful = 0
    no_solution = 1
    inadmissible = 2
    max_steps = 3
    non_finite_input = 4

    @property
    def message(self) -> str:
        """What the status means, in a sentence."""
        return _STATUS_MESSAGES[self]


_STATUS_MESSAGES = {
    SectionStatus.successful: "solved",
    SectionStatus.no_solution: "the BEM residual has no root (no momentum solution): zero induction used",
    SectionStatus.inadmissible: (
        f"the only root needs an induced velocity above {INDUCED_VELOCITY_LIMIT:g} times the undisturbed "
        "relative speed (a pole of the induction factors, not a physical state): zero induction used"),
    SectionStatus.max_steps: "the iterative solve did not converge within max_steps: zero induction used",
    SectionStatus.non_finite_input: "a non-finite inflow velocity or pitch: outputs are NaN",
}


class BEMOptions(eqx.Module):
    r"""Which corrections enter the induction (all static switches).

    Attributes:
        tip_loss: Prandtl tip loss (Eq. 2.39).
        hub_loss: Prandtl hub loss (Eq. 2.40).
        high_induction: Buhl's correction above $a = 0.4$ (Eqs. 2.42-2.43); off = plain
            momentum theory everywhere.
        drag_in_induction: include $c_d$ in the normal/tangential coefficients that drive
            the induction (the thesis does, Eqs. 2.44-2.45; CCBlade ``usecd``; AeroDyn
            ``AIDrag``/``TIDrag``). Drag always enters the loads.
        wake_rotation: tangential induction $a'$ (off: $a' = 0$).
        end_nodes: how blade nodes on the hub or tip radius (where the loss factor $F$ is
            0) are treated, one of :data:`END_NODES`. ``"ccblade"`` (default, CCBlade):
            such a node is moved 1 % of the span inward and the loads are integrated over
            $[r_{hub}, \text{nodes}, r_{tip}]$ with zero load at both ends. ``"aerodyn"``
            (AeroDyn 15, for comparisons with OpenFAST): the nodes stay where they are; at
            a node whose tip- (or hub-) loss constant is 0 AeroDyn fixes the inductions to
            $a = 1$, $a' = 0$ (``BEMTU_InductionWithResidual``, ``FixedInductions``), so the
            node sees only the in-plane velocity at $\phi = 0$ and carries the loads of the
            angle of attack $-\theta$ (for the WindPACT deck at pitch 15 deg, -2.3 kN/m
            normal and -0.5 kN/m tangential at the tip); the loads are integrated over the
            nodes only (AeroDyn's line2 load mesh).

    Raises:
        InputError: ``end_nodes`` is not one of :data:`END_NODES`.
    """

    tip_loss: bool = eqx.field(static=True, default=True)
    hub_loss: bool = eqx.field(static=True, default=True)
    high_induction: bool = eqx.field(static=True, default=True)
    drag_in_induction: bool = eqx.field(static=True, default=True)
    wake_rotation: bool = eqx.field(static=True, default=True)
    end_nodes: str = eqx.field(static=True, default="ccblade")

    def __check_init__(self):
        one_of("BEMOptions.end_nodes", self.end_nodes, END_NODES)


class _Sections(eqx.Module):
    """Per-section inputs of the induction problem, in the mirrored (vx, vy >= 0) frame."""

    radius: Float[Array, " n"]
    chord: Float[Array, " n"]
    theta: Float[Array, " n"]  # twist + pitch, rad
    twist: Float[Array, " n"]  # rad
    solidity: Float[Array, " n"]  # sigma' = B c / (2 pi r)
    vx: Float[Array, " n"]
    vy: Float[Array, " n"]
    sx: Float[Array, " n"]
    sy: Float[Array, " n"]
    polars: PolarTable
    section: Int[Array, " n"]  # polar table row of each entry
    hub_radius: Float[Array, ""]
    tip_radius: Float[Array, ""]
    n_blades: int = eqx.field(static=True)
    options: BEMOptions = eqx.field(static=True)


class _Induction(eqx.Module):
    residual: Float[Array, " n"]
    a: Float[Array, " n"]
    ap: Float[Array, " n"]
    phi: Float[Array, " n"]  # true inflow angle (unmirrored), rad
    alpha: Float[Array, " n"]
    cl: Float[Array, " n"]
    cd: Float[Array, " n"]
    loss: Float[Array, " n"]


def _loss_factor(s: _Sections, phi):
    loss = jnp.ones_like(phi)
    if s.options.tip_loss:
        loss = loss * prandtl_tip_loss(s.radius, s.tip_radius, phi, s.n_blades)
    if s.options.hub_loss:
        loss = loss * prandtl_hub_loss(s.radius, s.hub_radius, phi, s.n_blades)
    return loss


def _airfoil(s: _Sections, phi):
    """True inflow angle, angle of attack and polar coefficients at mirrored angle phi."""
    # unmirror: atan2(s_x sin(phi), s_y cos(phi)) without the atan2 (phi in (-pi/2, pi))
    true_phi = jnp.where(s.sy > 0, s.sx * phi, s.sx * (jnp.pi - phi))
    true_phi = jnp.where(true_phi > jnp.pi, true_phi - 2.0 * jnp.pi,
                         jnp.where(true_phi <= -jnp.pi, true_phi + 2.0 * jnp.pi, true_phi))
    alpha = true_phi - s.theta
    cl, cd, _ = s.polars.coefficients(alpha, s.section)
    return true_phi, alpha, cl, cd


def _induction_coefficients(s: _Sections, cl, cd, sphi, cphi):
    """Normal and tangential force coefficients that drive the induction (thesis Eqs.
    2.44-2.45), in the mirrored frame: ``c_n = c_l' cos(phi) + c_d sin(phi)``,
    ``c_t = c_l' sin(phi) - c_d cos(phi)`` (``c_d`` only with ``drag_in_induction``)."""
    cl_m = s.sx * s.sy * cl
    cd_i = cd if s.options.drag_in_induction else jnp.zeros_like(cd)
    return cl_m * cphi + cd_i * sphi, cl_m * sphi - cd_i * cphi


def _evaluate(phi: Float[Array, " n"], s: _Sections) -> _Induction:
    """Ning's residual and the induction factors at inflow angle ``phi`` (mirrored frame)."""
    opt = s.options
    sphi, cphi = jnp.sin(phi), jnp.cos(phi)
    true_phi, alpha, cl, cd = _airfoil(s, phi)
    cn, ct = _induction_coefficients(s, cl, cd, sphi, cphi)
    loss = _loss_factor(s, phi)

    s_safe = jnp.where(jnp.abs(sphi) > 1e-300, sphi, 1e-300)
    sc = sphi * cphi
    sc_safe = jnp.where(jnp.abs(sc) > 1e-300, sc, 1e-300)
    kappa = s.solidity * cn / (4.0 * s_safe**2)  # F k
    if opt.wake_rotation:
        kappa_p = s.solidity * ct / (4.0 * sc_safe)  # F k'
        # vx cos(phi) (F - F k') written without the 1/cos singularity at phi = pi/2
        tangential = s.vx * (loss * cphi - s.solidity * ct / (4.0 * s_safe))
    else:
        kappa_p = jnp.zeros_like(kappa)
        tangential = s.vx * loss * cphi

    momentum = (kappa <= BUHL_SWITCH_K * loss) | (not opt.high_induction)
    if opt.high_induction:
        a_wm = axial_induction(kappa, loss)
    else:
        denom = loss + kappa
        a_wm = kappa / jnp.where(denom == 0, 1.0, denom)
    one_minus_a = 1.0 - a_wm
    # F / (1 - a): = F + F k on the momentum branch (finite as F -> 0)
    f_over = jnp.where(
        momentum, loss + kappa, loss / jnp.where(one_minus_a == 0, 1e-300, one_minus_a)
    )
    r_windmill = s.vy * sphi * f_over - tangential
    r_brake = s.vy * sphi * (loss - kappa) - tangential
    a_brake = jnp.where(kappa > loss, kappa / jnp.where(kappa > loss, kappa - loss, 1.0), 0.0)

    windmill = phi > 0
    denom_p = loss - kappa_p
    ap = kappa_p / jnp.where(denom_p == 0, 1e-300, denom_p)
    return _Induction(
        residual=jnp.where(windmill, r_windmill, r_brake),
        a=jnp.where(windmill, a_wm, a_brake),
        ap=ap,
        phi=true_phi,
        alpha=alpha,
        cl=cl,
        cd=cd,
        loss=loss,
    )


class AbstractInductionSolver(eqx.Module):
    """A method to solve the BEM equations of every section for the inflow angle.

    Subclasses implement :meth:`inflow_angle`; :func:`solve_sections` does the rest
    (induced velocities, validity, loads).
    """

    @abc.abstractmethod
    def inflow_angle(self, s: _Sections) -> tuple:
        r"""Solve for the inflow angle of every section: ``(phi, status)``, or
        ``(phi, status, at_geometric)`` where the solver has evaluated the residual's terms
        at the geometric inflow angle anyway (what a section without a solution gets), or
        ``(phi, status, at_geometric, at_root)`` where it has them at the root too
        (``at_geometric`` may then be None).

        Args:
            s: the sections' inputs in the mirrored frame ($v_x, v_y \ge 0$; module
                docstring), flattened to shape (n,).

        Returns:
            ``(phi, status)``: the mirrored-frame inflow angle, rad, shape (n,), and a
            :class:`SectionStatus` code per section (``successful`` where a root of the
            residual was found; physical validity is judged afterwards); optionally a third
            entry, the residual's terms at the geometric inflow angle (saves
            :func:`solve_sections` that evaluation).
        """


class _SignChange(eqx.Module):
    """The sub-interval chosen from a set of candidates, per section."""

    distance: Float[Array, " n"]  # of its secant estimate from phi_0 (inf: no sign change)
    lower: Float[Array, " n"]
    upper: Float[Array, " n"]
    f_lower: Float[Array, " n"]
    f_upper: Float[Array, " n"]


def _nearest_sign_change(x_lo, x_hi, f_lo, f_hi, phi_geom) -> _SignChange:
    """Of the candidate sub-intervals (shape (k, n)) with a sign change of the residual, the
    one whose secant estimate of the root lies nearest ``phi_geom`` (first on a tie)."""
    change = f_lo * f_hi <= 0
    df = f_hi - f_lo
    estimate = jnp.where(df != 0, x_lo - f_lo * (x_hi - x_lo) / jnp.where(df != 0, df, 1.0), 0.5 * (x_lo + x_hi))
    distance = jnp.where(change, jnp.abs(estimate - phi_geom), jnp.inf)
    k = jnp.argmin(distance, axis=0)
    pick = lambda a: jnp.take_along_axis(a, k[None], axis=0)[0]  # noqa: E731
    return _SignChange(distance=pick(distance), lower=pick(x_lo), upper=pick(x_hi), f_lower=pick(f_lo),
                       f_upper=pick(f_hi))


class InflowAngleBracket(AbstractInductionSolver):
    r"""Bracketed root of Ning's residual in the inflow angle (guaranteed convergence).

    The residual is scanned on $2 n_{scan}$ equal sub-intervals of
    $(\epsilon, \pi - \epsilon)$, the same for every section (30 deg apart by default,
    mirror symmetric about $\pi/2$; scalar angles, so XLA keeps their sines scalar), the
    one that holds the section's geometric inflow angle
    $\phi_0 = \operatorname{atan2}(v_x, v_y)$ split there (which keeps the root of least
    induction of a fast section, small $\phi_0$, apart from the singular neighbourhood of
    $\phi = 0$), and the propeller-brake interval $[-\pi/4, -\epsilon]$: $2 n_{scan} + 4$
    evaluations, $\epsilon = 10^{-6}$ rad. Of the sub-intervals with a sign change, the one whose
    secant estimate of the root lies nearest $\phi_0$ is refined by Chandrupatla's method
    (module docstring: the root of least induction, the same from either sense of
    rotation). A section with no sign change (no solution, e.g. no wind and no rotation)
    gets the geometric inflow angle.

    The intervals of $(0, \pi/2]$ (where $\phi_0$ lies) are scanned first; the $n_{scan}$
    of $(\pi/2, \pi)$ and the brake interval only where some section's nearest estimate
    so far lies farther from $\phi_0$ than $\min(\phi_0, \pi/2 - \phi_0)$, the least
    distance of an estimate there: the same choice, and for a turning rotor in wind
    (every root of least induction in $(0, \phi_0]$) $n_{scan} + 2$ evaluations fewer
    (measured: 138 against 119 us per solve of 3 x 17 sections on CPU).

    Attributes:
        rtol: relative tolerance on $\phi$.
        atol: absolute tolerance on $\phi$, rad.
        max_steps: iteration cap of the root finder.
        n_scan: half the number of common sub-intervals of $(0, \pi)$ in the initial scan.
        far_on_demand: scan $(\pi/2, \pi)$ and the brake interval only where a section
            may need them (below; the same root either way, False scans them always).
        residual_rtol: also stop where
            $|R(\phi)| \le \mathrm{residual\_rtol}\,(|v_x| + |v_y|)$ (the residual is a
            velocity of that scale; this is round-off level).

    ??? cite "References"

        - S. A. Ning, "A simple solution method for the blade element momentum equations
          with guaranteed convergence", Wind Energy 17(9), 1327-1345, 2014.
        - T. R. Chandrupatla, "A new hybrid quadratic/bisection algorithm for finding the
          zero of a nonlinear function without using derivatives", Advances in
          Engineering Software 28 (1997) 145-149.
    """

    rtol: float = eqx.field(static=True, default=4.0 * float(jnp.finfo(jnp.float64).eps))
    atol: float = eqx.field(static=True, default=1e-13)
    max_steps: int = eqx.field(static=True, default=100)
    n_scan: int = eqx.field(static=True, default=3)
    residual_rtol: float = eqx.field(static=True, default=1e-13)
    far_on_demand: bool = eqx.field(static=True, default=True)

    def __check_init__(self):
        one_of("InflowAngleBracket.far_on_demand", self.far_on_demand, (True, False))

    def inflow_angle(self, s):
        eps = _EPS_PHI
        phi_geom = jnp.arctan2(s.vx, s.vy)  # mirrored frame: [0, pi/2]
        # one grid for every section, mirror symmetric about pi/2 (the geometric angle of a
        # parked section; scalar angles keep their sines and cosines scalar in XLA), plus the
        # section's own geometric angle, which splits the interval its root of least induction
        # lies in from the singular neighbourhood of phi = 0 (fast sections, small phi_0)
        m = 2 * self.n_scan
        common = [eps] + [k * jnp.pi / m for k in range(1, m)] + [jnp.pi - eps]
        lower_half, upper_half = jnp.array(common[: self.n_scan + 1]), jnp.array(common[self.n_scan:])

        def residuals(angles):  # (k,) common angles -> (k, n)
            return jax.vmap(lambda p: _evaluate(jnp.full_like(s.vx, p), s).residual)(angles)

        # first (0, pi/2], where the geometric angle lies (0 <= phi_0 <= pi/2 in the mirrored
        # frame): its intervals, the one holding the node ending at the node, and one more
        # interval from the node to that interval's upper end
        f_lower_half = residuals(lower_half)  # (n_scan + 1, n)
        node = jnp.clip(phi_geom, eps, jnp.pi - eps)
        at_node = _evaluate(node, s)
        f_node = at_node.residual
        holds = (lower_half[:-1, None] < node[None]) & (node[None] <= lower_half[1:, None])  # (n_scan, n)
        c_lo = jnp.broadcast_to(lower_half[:-1, None], holds.shape)
        c_hi = jnp.broadcast_to(lower_half[1:, None], holds.shape)
        up = jnp.sum(jnp.where(holds, c_hi, 0.0), axis=0)
        f_up = jnp.sum(jnp.where(holds, f_lower_half[1:], 0.0), axis=0)
        near = _nearest_sign_change(
            jnp.concatenate([c_lo, node[None]]), jnp.concatenate([jnp.where(holds, node[None], c_hi), up[None]]),
            jnp.concatenate([f_lower_half[:-1], f_node[None]]),
            jnp.concatenate([jnp.where(holds, f_node[None], f_lower_half[1:]), f_up[None]]), phi_geom)

        def with_far_intervals():
            # (pi/2, pi) and the propeller-brake interval [-pi/4, -eps]: the root of a
            # parked, idling or braking section, or of one whose (0, pi/2] has none
            f_upper_half = jnp.concatenate([f_lower_half[-1:], residuals(upper_half[1:])])
            brake = jnp.array([-0.25 * jnp.pi, -eps])
            f_brake = residuals(brake)
            k = upper_half.shape[0] - 1
            far = _nearest_sign_change(
                jnp.concatenate([jnp.broadcast_to(upper_half[:-1, None], (k,) + node.shape),
                                 jnp.broadcast_to(brake[0], node.shape)[None]]),
                jnp.concatenate([jnp.broadcast_to(upper_half[1:, None], (k,) + node.shape),
                                 jnp.broadcast_to(brake[1], node.shape)[None]]),
                jnp.concatenate([f_upper_half[:-1], f_brake[:1]]), jnp.concatenate([f_upper_half[1:], f_brake[1:]]),
                phi_geom)
            nearer = far.distance < near.distance
            return jax.tree_util.tree_map(lambda a, b: jnp.where(nearer, a, b), far, near)

        # a secant estimate in (pi/2, pi) lies at least pi/2 - phi_0 from phi_0, one in the
        # brake interval at least phi_0: where every section's nearest estimate in (0, pi/2]
        # is closer (a turning rotor in wind), the far intervals cannot be chosen and are not
        # evaluated (5 of the 2 n_scan + 4 evaluations)
        decided = near.distance < jnp.minimum(phi_geom, 0.5 * jnp.pi - phi_geom)
        if self.far_on_demand:
            chosen = jax.lax.cond(jnp.all(decided), lambda: near, with_far_intervals)
        else:
            chosen = with_far_intervals()
        bracketed = jnp.isfinite(chosen.distance)
        # the unbracketed fallback solves phi - phi_geom = 0 on [phi_geom - 1, phi_geom + 1]
        # (from 0 for a non-finite input, which then costs no iterations)
        phi_geom = jnp.where(jnp.isfinite(phi_geom), phi_geom, 0.0)
        lower = jnp.where(bracketed, chosen.lower, phi_geom - 1.0)
        upper = jnp.where(bracketed, chosen.upper, phi_geom + 1.0)
        f_lower = jnp.where(bracketed, chosen.f_lower, -1.0)
        f_upper = jnp.where(bracketed, chosen.f_upper, 1.0)

        def fn(phi, args):
            sec, ok, phi0 = args
            return jnp.where(ok, _evaluate(phi, sec).residual, phi - phi0)

        sol = optx.root_find(
            fn,
            Chandrupatla(rtol=self.rtol, atol=self.atol),
            first_point(lower, upper),
            args=(s, bracketed, phi_geom),
            options=dict(lower=lower, upper=upper, f_lower=f_lower, f_upper=f_upper,
                         ftol=self.residual_rtol * (s.vx + s.vy)),
            max_steps=self.max_steps,
            throw=False,
            tags=frozenset({lx.diagonal_tag}),
            adjoint=optx.ImplicitAdjoint(linear_solver=lx.Diagonal()),
        )
        status = jnp.where(
            ~bracketed, SectionStatus.no_solution,
            jnp.where(sol.result == optx.RESULTS.successful, SectionStatus.successful, SectionStatus.max_steps))
        # the node is the geometric angle (but for phi_0 < eps): the fallback's evaluation
        return sol.value, status, at_node


class FixedPointInduction(AbstractInductionSolver):
    r"""The thesis' fixed-point iteration on $(a, a')$ (Fig. 2.4).

    From $(a, a')$: $\phi$ from Eq. 2.25, $\alpha$, $c_l$, $c_d$, $F$ (Eq. 2.41), the
    local thrust coefficient

    $$C_T = \frac{\sigma' (1 - a)^2 c_n}{\sin^2\phi}$$

    (Eq. 2.47 without the stray "1 +" of the extracted text), then $a$ from Eq. 2.43
    (Buhl) if $C_T > 0.96 F$, else Eq. 2.44 (momentum), and $a'$ from Eq. 2.45. Optional
    under-relaxation $a \leftarrow a + w (a_{new} - a)$. Not guaranteed to converge;
    ``converged`` says.

    Attributes:
        rtol: relative tolerance on $(a, a')$.
        atol: absolute tolerance on $(a, a')$.
        max_steps: iteration cap.
        relaxation: $w \in (0, 1]$.
        initial_induction: starting $a$ (thesis: anything in 0..0.4); $a'$ starts at 0.

    ??? cite "References"

        - D. Ju, "Modeling of a Wind Turbine Rotor-Blade System and its Applications",
          PhD thesis, University of Calgary, 2017, doi:10.11575/PRISM/26945.
    """

    rtol: float = eqx.field(static=True, default=1e-12)
    atol: float = eqx.field(static=True, default=1e-12)
    max_steps: int = eqx.field(static=True, default=500)
    relaxation: float = eqx.field(static=True, default=1.0)
    initial_induction: float = eqx.field(static=True, default=0.3)

    def inflow_angle(self, s):
        opt = s.options

        def update(y, sec):
            a, ap = y
            phi = jnp.arctan2(sec.vx * (1.0 - a), sec.vy * (1.0 + ap))
            sphi, cphi = jnp.sin(phi), jnp.cos(phi)
            _, _, cl, cd = _airfoil(sec, phi)
            cn, ct = _induction_coefficients(sec, cl, cd, sphi, cphi)
            loss = jnp.maximum(_loss_factor(sec, phi), 1e-12)
            s2 = jnp.maximum(sphi**2, 1e-300)
            thrust_coeff = sec.solidity * (1.0 - a) ** 2 * cn / s2
            if opt.high_induction:
                a_new = axial_induction_from_thrust(thrust_coeff, loss)
                momentum = thrust_coeff <= 0.96 * loss
                a_new = jnp.where(momentum, 1.0 / (1.0 + 4.0 * loss * s2 / jnp.where(cn == 0, 1e-300, sec.solidity * cn)), a_new)
            else:
                a_new = 1.0 / (1.0 + 4.0 * loss * s2 / jnp.where(cn == 0, 1e-300, sec.solidity * cn))
            if opt.wake_rotation:
                sc = jnp.where(jnp.abs(sphi * cphi) > 1e-300, sphi * cphi, 1e-300)
                ap_new = 1.0 / (-1.0 + 4.0 * loss * sc / jnp.where(ct == 0, 1e-300, sec.solidity * ct))
            else:
                ap_new = jnp.zeros_like(ap)
            w = self.relaxation
            return (a + w * (a_new - a), ap + w * (ap_new - ap))

        y0 = (jnp.full_like(s.vx, self.initial_induction), jnp.zeros_like(s.vx))
        sol = optx.fixed_point(
            update,
            optx.FixedPointIteration(rtol=self.rtol, atol=self.atol),
            y0,
            args=s,
            max_steps=self.max_steps,
            throw=False,
        )
        a, ap = sol.value
        phi = jnp.arctan2(s.vx * (1.0 - a), s.vy * (1.0 + ap))
        ok = (sol.result == optx.RESULTS.successful) & jnp.isfinite(phi)
        status = jnp.where(ok, SectionStatus.successful, SectionStatus.max_steps)
        return jnp.where(jnp.isfinite(phi), phi, jnp.arctan2(s.vx, s.vy)), jnp.broadcast_to(status, phi.shape)


#: :class:`InflowAngleTable` accepts a last Newton step of at most this fraction of the one
#: before it (quadratic convergence: the root is then within about this fraction of the
#: last step), or of at most :data:`ROUND_OFF_STEP` rad
CONTRACTION = 0.01
ROUND_OFF_STEP = 1e-12
#: the relative difference within which a solve's section data (radius, chord, twist,
#: polars) are the table's own (:meth:`InflowAngleTable.checked`): round-off only
SAME_DATA_RTOL = 1e-12


class InflowAngleTable(AbstractInductionSolver):
    r"""Newton's method on Ning's residual from a tabulated root: the root of
    :class:`InflowAngleBracket`, for the many solves of a time simulation, at less than half
    its cost (48 against 115 us for 3 x 17 sections on one core).

    Ning's residual is homogeneous of degree one in $(v_x, v_y)$ (each of its two terms
    is one of them times a function of $\phi$), so a section's root depends on its inflow
    only through the geometric inflow angle $\phi_0 = \operatorname{atan2}(v_x, v_y)$,
    and otherwise on its pitch $\theta_p$ (and on its fixed radius, chord, twist and
    polar). :meth:`build` solves the bracket once for every section on a grid of
    $\phi_0 \in [0, \pi/2]$ (``inflow_angles`` nodes) times
    $\theta_p \in$ ``pitch_range_deg`` (``pitches`` nodes). A solve then, per section:

    1. interpolates the root bilinearly in its cell (the guess);
    2. takes ``newton_steps`` Newton steps $\phi \leftarrow \phi - R/R_\phi$
       ($R_\phi$ by forward-mode AD), which carry no gradient;
    3. takes one more, through which the gradients flow: at the root it gives
       $\partial\phi/\partial p = -R_p / R_\phi$ for every input $p$, the implicit
       function theorem (what ``optimistix.ImplicitAdjoint`` gives the bracket), without
       differentiating the steps before it. The residual's terms at the root (induction
       factors, polar, loss factor) are those of this step's point, carried to the root
       to first order along their tangents (the error is of the order of the step
       squared): no further evaluation.

    A section's result is accepted where its inflow is in the windmill quadrant
    ($v_x, v_y \ge 0$) with $\phi_0$ above the first node spacing (not the degenerate
    root $\phi \to 0$ of no wind), its pitch within the table, the four nodes of its cell were
    solved with roots within ``cell_spread`` rad of each other (so no switch between
    roots of the residual lies inside the cell: the guess is near the root the bracket
    chooses), the root is within ``cell_spread`` of the guess, and the Newton steps
    converge quadratically: the last step at most ``step_tol`` rad and at most
    :data:`CONTRACTION` times the one before it (with ``newton_steps`` >= 1; a slow, linear
    convergence, e.g. near $\phi_0 = 0$, can take a small step far from the root). Where any section is not accepted, the bracket solves
    them all (``jax.lax.cond``: only then; under ``vmap`` the two branches both run) and
    gives their roots to the sections not accepted. So the root is the bracket's to
    within about the square of ``step_tol`` over the residual's curvature (measured on
    the WindPACT rotor, ``tests/aero/test_bem_table.py``). A table built for other
    sections (another chord, twist, radius, polar or BEM options than the solve's) is
    not used: the bracket solves (:meth:`checked` says so with a
    :class:`jaxrotor.errors.PerformanceWarning` naming what differs, where that is known
    outside ``jit``).

    As constructed (``root`` None) it solves as its ``bracket``; a
    :class:`jaxrotor.system.RotorSystem` with an unbuilt table builds it once per solve
    (:func:`jaxrotor.system.prepare`); build it once yourself
    (``InflowAngleTable().build(turbine, options)``) to share it between solves.

    Attributes:
        bracket: the bracket solver of the table's nodes and of the fallback.
        inflow_angles: nodes of $\phi_0$ over $[0, \pi/2]$.
        pitch_range_deg: the pitch range of the table, deg.
        pitches: nodes of the pitch over ``pitch_range_deg``.
        newton_steps: Newton steps before the differentiable one.
        step_tol: the largest last Newton step accepted, rad.
        cell_spread: the largest spread of a cell's node roots, and distance of the root
            from the guess, accepted, rad.
        options: the BEM corrections the table was built with (None: not built).
        root: the mirrored-frame root at each node, rad, shape
            (n, ``inflow_angles``, ``pitches``) for the n sections (None: not built).
        usable: whether each cell's guess can be used, shape
            (n, ``inflow_angles`` - 1, ``pitches`` - 1).
        sections: the sections the table was built for: radius, chord, twist, m and
            rad, each shape (n,), the hub and tip radius, m, and the polars.
        serves: whether the table serves the solves' sections (:meth:`checked`), or None:
            each solve compares the sections' data with the table's.

    ??? cite "References"

        - S. A. Ning, "A simple solution method for the blade element momentum equations
          with guaranteed convergence", Wind Energy 17(9), 1327-1345, 2014.
    """

    bracket: InflowAngleBracket = eqx.field(static=True, default=InflowAngleBracket())
    inflow_angles: int = eqx.field(static=True, default=46)
    pitch_range_deg: tuple[float, float] = eqx.field(static=True, default=(-10.0, 44.0))
    pitches: int = eqx.field(static=True, default=28)
    newton_steps: int = eqx.field(static=True, default=2)
    step_tol: float = eqx.field(static=True, default=1e-6)
    cell_spread: float = eqx.field(static=True, default=0.1)
    options: BEMOptions | None = eqx.field(static=True, default=None)
    root: Float[Array, "n n_phi n_pitch"] | None = None
    usable: Bool[Array, "n n_phi-1 n_pitch-1"] | None = None
    sections: tuple | None = None
    serves: Bool[Array, ""] | None = None

    def __check_init__(self):
        owner = "InflowAngleTable"
        lo, hi = self.pitch_range_deg
        if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
            raise InputError(f"{owner}.pitch_range_deg: needs lower < upper, got {self.pitch_range_deg}")
        for name in ("inflow_angles", "pitches", "newton_steps"):
            v, least = getattr(self, name), 0 if name == "newton_steps" else 2
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < least:
                raise InputError(f"{owner}.{name}: must be an integer >= {least}"
                                 + ("" if name == "newton_steps" else " (nodes)") + f", got {v!r}")
        positive(owner, "step_tol", self.step_tol)
        positive(owner, "cell_spread", self.cell_spread)

    @property
    def built(self) -> bool:
        """Whether the table has been built (:meth:`build`)."""
        return self.root is not None

    def build(self, turbine: Turbine, options: BEMOptions = BEMOptions()) -> InflowAngleTable:
        """The solver with its table for the sections of ``turbine`` (no gradient flows
        into the table: the last Newton step carries it).

        Args:
            turbine: the turbine whose sections (:func:`section_radius`) are tabulated.
            options: the BEM corrections of the solves it will serve.

        Returns:
            The :class:`InflowAngleTable` with ``options``, ``root``, ``usable`` and
            ``sections`` set.
        """
        turbine = jax.lax.stop_gradient(turbine)
        phi0 = jnp.linspace(0.0, 0.5 * jnp.pi, self.inflow_angles)
        pitch = jnp.radians(jnp.linspace(*self.pitch_range_deg, self.pitches))
        nodes_phi, nodes_pitch = (a.reshape(-1) for a in jnp.meshgrid(phi0, pitch, indexing="ij"))
        n = section_radius(turbine, options).shape[0]
        cols = lambda a: jnp.broadcast_to(a[:, None], (a.shape[0], n))  # noqa: E731
        s, *_ = _section_inputs(turbine, cols(jnp.sin(nodes_phi)), cols(jnp.cos(nodes_phi)), nodes_pitch, options)
        phi, status = self.bracket.inflow_angle(s)[:2]
        grid = lambda a: a.reshape(self.inflow_angles, self.pitches, n).transpose(2, 0, 1)  # noqa: E731
        root, solved = grid(phi), grid(status == SectionStatus.successful)
        corners = lambda a: jnp.stack([a[:, :-1, :-1], a[:, 1:, :-1], a[:, :-1, 1:], a[:, 1:, 1:]])  # noqa: E731
        usable = jnp.all(corners(solved), axis=0) & (jnp.ptp(corners(root), axis=0) <= self.cell_spread)
        sections = (s.radius[:n], s.chord[:n], turbine.aero_blade.twist, s.hub_radius, s.tip_radius, s.polars)
        return dataclasses.replace(self, options=options, root=root, usable=usable, sections=sections)

    def checked(self, turbine: Turbine, options: BEMOptions = BEMOptions()) -> InflowAngleTable:
        """The table with ``serves`` set: whether it was built for the sections of
        ``turbine`` with ``options`` (their data compared with the table's, once, instead
        of at every solve; :func:`jaxrotor.system.prepare` does this).

        Args:
            turbine: the turbine of the solves.
            options: their BEM corrections.

        Returns:
            The :class:`InflowAngleTable` with ``serves`` a bool (traced under ``jit``).
        """
        if not self.built:
            return self
        s, *_ = _section_inputs(turbine, jnp.ones(()), jnp.ones(()), jnp.zeros(()), options)
        agreement = self._agreement(s)
        serves = jnp.asarray(_all_agree(agreement))
        if is_concrete(serves) and not bool(serves):  # (known only outside jit: said once per check)
            differ = [name for name, same in agreement.items() if not bool(same)]
            warnings.warn(f"InflowAngleTable: built for other sections than these ({', '.join(differ)} differ): "
                          "every solve goes to the bracket (the same results, about 2 x slower); build the table "
                          "for this turbine and these BEM options (jaxrotor.aero.inflow_angle_table)",
                          PerformanceWarning, stacklevel=2)
        return dataclasses.replace(self, serves=serves)

    def _agreement(self, s: _Sections) -> dict:
        """Per item of the sections' data, whether the table's is the same (a bool, traced
        under ``jit``); ``{"BEM options or table shapes": False}`` where they differ
        statically."""
        radius, chord, twist, hub, tip, polars = self.sections
        if (s.options != self.options or polars.alpha.shape != s.polars.alpha.shape
                or polars.cl.shape != s.polars.cl.shape or radius.shape[0] != s.polars.cl.shape[0]):
            return {"BEM options or table shapes": False}
        k = s.section
        # equal to round-off: the sections' radii are derived (section_radius), and a build
        # under jit and a check outside it differ by ~1e-15 m (with == the table was then
        # silently not used: every solve went to the bracket)
        same = lambda a, b: jnp.all(jnp.abs(a - b) <= SAME_DATA_RTOL * (1.0 + jnp.abs(b)))  # noqa: E731
        return {"radius": same(radius[k], s.radius), "chord": same(chord[k], s.chord),
                "hub radius": same(hub, s.hub_radius), "tip radius": same(tip, s.tip_radius),
                "polar angles": same(polars.alpha, s.polars.alpha), "lift": same(polars.cl, s.polars.cl),
                "drag": same(polars.cd, s.polars.cd), "twist": same(twist[k], s.twist)}

    def inflow_angle(self, s):
        if not self.built:
            return self.bracket.inflow_angle(s)
        serves = _all_agree(self._agreement(s)) if self.serves is None else self.serves
        if serves is False:
            return self.bracket.inflow_angle(s)
        # 1. the guess: bilinear in the cell of (phi_0, pitch)
        phi0 = jnp.arctan2(s.vx, s.vy)  # mirrored frame: [0, pi/2]
        pitch = s.theta - s.twist
        lo, hi = (float(np.radians(v)) for v in self.pitch_range_deg)
        u = phi0 * ((self.inflow_angles - 1) / (0.5 * np.pi))
        v = (pitch - lo) * ((self.pitches - 1) / (hi - lo))
        # (the first cell, phi_0 below one node spacing, holds the degenerate root phi -> 0 of
        # no wind: left to the bracket)
        inside = (s.sx > 0) & (s.sy > 0) & (u >= 1.0) & (v >= 0.0) & (v <= self.pitches - 1) & jnp.isfinite(u) & serves
        i = jnp.clip(jnp.floor(jnp.where(inside, u, 0.0)), 0, self.inflow_angles - 2).astype(int)
        j = jnp.clip(jnp.floor(jnp.where(inside, v, 0.0)), 0, self.pitches - 2).astype(int)
        fu, fv = jnp.clip(u - i, 0.0, 1.0), jnp.clip(v - j, 0.0, 1.0)
        k = s.section
        r = self.root
        guess = ((1.0 - fu) * ((1.0 - fv) * r[k, i, j] + fv * r[k, i, j + 1])
                 + fu * ((1.0 - fv) * r[k, i + 1, j] + fv * r[k, i + 1, j + 1]))
        guess = jax.lax.stop_gradient(jnp.where(inside, guess, phi0))

        # 2. Newton steps without gradient
        still = jax.lax.stop_gradient(s)
        ones = jnp.ones_like(guess)
        phi, previous = guess, jnp.full_like(guess, jnp.inf)
        for _ in range(self.newton_steps):
            res, slope = jax.jvp(lambda p: _evaluate(p, still).residual, (phi,), (ones,))
            previous = res / jnp.where(slope == 0, 1.0, slope)
            phi = phi - previous
        # 3. the last one with the gradient (the implicit function theorem), the residual's
        # terms carried along their tangents to its root
        phi = jax.lax.stop_gradient(phi)
        at, tangent = jax.jvp(lambda p: _evaluate(p, s), (phi,), (ones,))
        slope = jax.lax.stop_gradient(tangent.residual)
        step = -at.residual / jnp.where(slope == 0, 1.0, slope)
        root = phi + step
        at_root = jax.tree_util.tree_map(lambda a, da: a + da * step, at, tangent)
        # converging quadratically: the last step small, and small against the one before it
        # (a slow, linear convergence, e.g. across a kink of the polar, can take a small
        # step far from the root)
        converging = (jnp.abs(step) <= self.step_tol) & (
            jnp.abs(step) <= jnp.maximum(CONTRACTION * jnp.abs(previous), ROUND_OFF_STEP))
        accepted = (inside & self.usable[k, i, j] & (slope != 0) & converging
                    & (jnp.abs(root - guess) <= self.cell_spread))
        successful = jnp.full(root.shape, SectionStatus.successful)

        def with_bracket():
            phi_b, status_b = self.bracket.inflow_angle(s)[:2]
            phi_m = jnp.where(accepted, root, phi_b)
            return phi_m, jnp.where(accepted, successful, status_b), _evaluate(phi_m, s)

        phi, status, at_root = jax.lax.cond(jnp.all(accepted), lambda: (root, successful, at_root), with_bracket)
        return phi, status, None, at_root


def _all_agree(agreement: dict):
    """Whether every item of :meth:`InflowAngleTable._agreement` agrees: False (static)
    where one differs statically, else a (possibly traced) bool."""
    if any(a is False for a in agreement.values()):
        return False
    return jnp.all(jnp.stack([jnp.asarray(a) for a in agreement.values()]))


#: the tables :func:`inflow_angle_table` has built in this process, by solver, options and
#: the sections' data
_TABLES: dict = {}


def inflow_angle_table(turbine: Turbine, options: BEMOptions = BEMOptions(),
                       solver: InflowAngleTable = InflowAngleTable()) -> InflowAngleTable:
    """``solver`` with its table built for the sections of ``turbine``, once per process for
    the same sections (the table of a turbine whose aerodynamic data, BEM options and
    solver settings are equal is reused: a sweep's chunks and an identification's solves
    build it once).

    Args:
        turbine: the turbine (concrete arrays: a traced one is built every call).
        options: the BEM corrections of the solves.
        solver: the table's settings (unbuilt).

    Returns:
        The built :class:`InflowAngleTable`.
    """
    if not isinstance(solver, InflowAngleTable) or solver.built:
        raise InputError(f"inflow_angle_table: solver must be an unbuilt InflowAngleTable, got {solver!r}")
    blade, rotor = turbine.aero_blade, turbine.rotor
    data = (blade.radius, blade.chord, blade.twist, blade.polars.alpha, blade.polars.cl, blade.polars.cd,
            rotor.hub_radius, rotor.tip_radius)
    if not is_concrete(data):
        return solver.build(turbine, options)
    digest = hashlib.sha256(b"".join(np.ascontiguousarray(np.asarray(x, float)).tobytes() for x in data))
    key = (repr(solver), repr(options), rotor.n_blades, digest.hexdigest())
    if key not in _TABLES:
        _TABLES[key] = _build_table(solver, turbine, options)
    return _TABLES[key]


_build_table = eqx.filter_jit(lambda solver, turbine, options: solver.build(turbine, options))


class SectionSolution(eqx.Module):
    r"""BEM solution per blade section.

    Every field has shape (n,), or (B, n) for several blades.

    Attributes:
        radius: analysis radius, m.
        inflow_angle: $\phi$, rad, between the relative wind and the rotor plane.
        angle_of_attack: $\alpha = \phi - \text{twist} - \text{pitch}$, rad.
        axial_induction: $a = u / v_x$ (0 where $v_x = 0$, where it is undefined).
        tangential_induction: $a' = v / v_y$ (0 where $v_y = 0$, where it is undefined).
        axial_induced_velocity: $u$, m/s, the reduction of the axial inflow
            ($v_x (1 - a)$ is the axial relative speed at the section).
        tangential_induced_velocity: $v$, m/s, the swirl added to the in-plane inflow
            ($v_y + v$ is the in-plane relative speed); finite for a parked rotor.
        cl: lift coefficient at $\alpha$.
        cd: drag coefficient at $\alpha$.
        loss_factor: $F = F_{tip} F_{hub}$.
        relative_speed: $W$, m/s.
        normal_load: force per unit span normal to the rotor plane (downwind +), N/m.
        tangential_load: force per unit span in the rotor plane, in the direction of
            rotation +, N/m.
        status: :class:`SectionStatus` code of the induction solve (int).
    """

    radius: Float[Array, " n"]
    inflow_angle: Float[Array, " n"]
    angle_of_attack: Float[Array, " n"]
    axial_induction: Float[Array, " n"]
    tangential_induction: Float[Array, " n"]
    axial_induced_velocity: Float[Array, " n"]
    tangential_induced_velocity: Float[Array, " n"]
    cl: Float[Array, " n"]
    cd: Float[Array, " n"]
    loss_factor: Float[Array, " n"]
    relative_speed: Float[Array, " n"]
    normal_load: Float[Array, " n"]
    tangential_load: Float[Array, " n"]
    status: Int[Array, " n"]

    @property
    def converged(self) -> Bool[Array, " n"]:
        """Whether each section has a physical solution (``status == successful``)."""
        return self.status == SectionStatus.successful


def blade_element_loads(air_density, chord, relative_speed, inflow_angle, cl, cd):
    r"""Loads per unit span of a blade element (thesis Eqs. 2.33-2.34).

    $$p_n = \tfrac12 \rho W^2 c\, (c_l \cos\phi + c_d \sin\phi), \qquad
    p_t = \tfrac12 \rho W^2 c\, (c_l \sin\phi - c_d \cos\phi)$$

    $p_n$ normal to the rotor plane (downwind +), $p_t$ in the plane (direction of
    rotation +). All arguments broadcast.

    Args:
        air_density: $\rho$, kg/m^3.
        chord: $c$, m.
        relative_speed: $W$, m/s.
        inflow_angle: $\phi$, rad.
        cl: lift coefficient $c_l$.
        cd: drag coefficient $c_d$.

    Returns:
        ``(p_n, p_t)``, N/m, the broadcast shape.
    """
    q_c = 0.5 * air_density * relative_speed**2 * chord
    sphi, cphi = jnp.sin(inflow_angle), jnp.cos(inflow_angle)
    return q_c * (cl * cphi + cd * sphi), q_c * (cl * sphi - cd * cphi)


def section_radius(turbine: Turbine, options: BEMOptions = BEMOptions()) -> Float[Array, " n"]:
    """The radii at which the BEM is evaluated: the AeroDyn node radii.

    With ``options.end_nodes == "ccblade"`` (default) an end node lying exactly on the hub
    or tip radius (where $F = 0$ and BEM is singular) is moved inward to 1 % of the span
    from that end, as CCBlade does (chord and twist stay those of the node); with
    ``"aerodyn"`` the nodes stay (:class:`BEMOptions`).

    Args:
        turbine: the turbine (aero blade, rotor radii).
        options: the BEM options (only ``end_nodes`` matters).

    Returns:
        The section radii, m, shape (n,).
    """
    r = turbine.aero_blade.radius
    if options.end_nodes == "aerodyn":
        return r
    rh, rt = turbine.rotor.hub_radius, turbine.rotor.tip_radius
    nd = (r - r[0]) / (r[-1] - r[0])
    nd_hub = jnp.minimum(0.01, 0.5 * (nd[0] + nd[1]))
    nd_tip = jnp.maximum(0.99, 0.5 * (nd[-2] + nd[-1]))
    r0 = jnp.where(r[0] <= rh, jnp.interp(nd_hub, nd, r), r[0])
    r1 = jnp.where(r[-1] >= rt, jnp.interp(nd_tip, nd, r), r[-1])
    return r.at[0].set(r0).at[-1].set(r1)


def load_radii(turbine: Turbine, options: BEMOptions = BEMOptions()) -> Float[Array, " P2"]:
    r"""The radii over which section loads are integrated along the span (linear between
    them).

    Pair with :func:`loads_at_load_radii`.

    Args:
        turbine: the turbine (aero blade, rotor radii).
        options: the BEM options (only ``end_nodes`` matters).

    Returns:
        $[r_{hub}, \text{sections}, r_{tip}]$ with ``end_nodes="ccblade"``, shape (n + 2,);
        the :func:`section_radius` alone with ``"aerodyn"``, shape (n,); m.
    """
    r = section_radius(turbine, options)
    if options.end_nodes == "aerodyn":
        return r
    rotor = turbine.rotor
    return jnp.concatenate([jnp.reshape(rotor.hub_radius, (1,)), r, jnp.reshape(rotor.tip_radius, (1,))])


def loads_at_load_radii(loads: Float[Array, "... n"], options: BEMOptions = BEMOptions()) -> Float[Array, "... P2"]:
    """Section loads at the :func:`load_radii`.

    Args:
        loads: loads at the sections (last axis), any unit, shape (..., n).
        options: the BEM options (only ``end_nodes`` matters).

    Returns:
        With ``end_nodes="ccblade"``, zero added at the hub and tip radii, shape
        (..., n + 2); unchanged with ``"aerodyn"``.
    """
    if options.end_nodes == "aerodyn":
        return loads
    pad = [(0, 0)] * (loads.ndim - 1) + [(1, 1)]
    return jnp.pad(loads, pad)


def _section_inputs(turbine: Turbine, vx, vy, pitch, options: BEMOptions):
    """The flat induction problem of :func:`solve_sections`: ``(s, shape, fixed0, radius0,
    finite)``: the sections in the mirrored frame (:class:`_Sections`, shape (B n,)), the
    broadcast shape of the inputs, AeroDyn's fixed-induction nodes and the section radii
    (shape (n,)), and where the inputs are finite."""
    blade, rotor = turbine.aero_blade, turbine.rotor
    radius0 = section_radius(turbine, options)
    # AeroDyn's fixed-induction nodes (F = 0 by construction) are solved at CCBlade's
    # inset radius, to keep the unused solve well posed, and overridden below
    fixed0 = jnp.zeros(radius0.shape, bool)
    if options.end_nodes == "aerodyn":
        if options.tip_loss:
            fixed0 = fixed0 | (radius0 >= rotor.tip_radius)
        if options.hub_loss:
            fixed0 = fixed0 | (radius0 <= rotor.hub_radius)
        radius_solve = jnp.where(fixed0, section_radius(turbine), radius0)
    else:
        radius_solve = radius0
    vx = jnp.asarray(vx, float)
    vy = jnp.asarray(vy, float)
    shape = jnp.broadcast_shapes(vx.shape, vy.shape, radius0.shape)
    # several blades (shape (B, n)) are solved as one flat problem: one root-finding loop
    # over all B n sections is much cheaper than a vmap of B loops
    tile = lambda v: jnp.broadcast_to(v, shape).reshape(-1)  # noqa: E731
    radius = tile(radius_solve)
    chord = tile(blade.chord)
    vx, vy = tile(vx), tile(vy)
    pitch = jnp.asarray(pitch, float)
    pitch_b = jnp.broadcast_to(pitch[..., None] if pitch.ndim else pitch, shape[:-1] + (1,)) if len(shape) > 1 else pitch
    theta = tile(blade.twist + pitch_b)
    # a non-finite input propagates into NaN outputs (no bracket holds it; the root finder's
    # fallback for it starts from a finite angle, so it costs no iterations) and is reported
    finite = jnp.isfinite(vx) & jnp.isfinite(vy) & jnp.isfinite(theta)
    s = _Sections(
        radius=radius,
        chord=chord,
        theta=theta,
        twist=tile(blade.twist),
        solidity=rotor.n_blades * chord / (2.0 * jnp.pi * radius),
        vx=jnp.abs(vx),
        vy=jnp.abs(vy),
        sx=jnp.where(vx < 0, -1.0, 1.0),
        sy=jnp.where(vy < 0, -1.0, 1.0),
        polars=blade.polars,
        section=tile(jnp.arange(radius0.shape[0])),
        hub_radius=rotor.hub_radius,
        tip_radius=rotor.tip_radius,
        n_blades=rotor.n_blades,
        options=options,
    )
    return s, shape, fixed0, radius0, finite


def solve_sections(
    turbine: Turbine,
    vx: Float[Array, " n"],
    vy: Float[Array, " n"],
    pitch: Float[Array, ""],
    *,
    options: BEMOptions = BEMOptions(),
    solver: AbstractInductionSolver = InflowAngleBracket(),
) -> SectionSolution:
    r"""Solve the steady BEM equations at every section of one blade (or of several).

    Args:
        turbine: the turbine (aero blade, rotor radii, air density).
        vx: relative inflow $v_x$ normal to the rotor plane at each section (wind minus
            blade out-of-plane velocity), m/s, shape (n,) or (B, n) for B blades at once;
            positive downwind; any sign, 0 included (no wind).
        vy: relative inflow $v_y$ in the rotor plane ($\Omega r$ plus blade in-plane
            velocity against the rotation), m/s, shape (n,) or (B, n); positive for normal
            rotation; any sign, 0 included (parked).
        pitch: blade pitch, rad (positive to feather: lowers the angle of attack), scalar
            or (B,).
        options: corrections (:class:`BEMOptions`).
        solver: :class:`InflowAngleBracket` (default), :class:`InflowAngleTable` or
            :class:`FixedPointInduction`.

    Returns:
        :class:`SectionSolution` at the radii of :func:`section_radius`, every field of the
        broadcast shape of ``vx`` and ``vy`` ((n,) or (B, n)). Sections without a physical
        solution carry zero induction and say why in ``status`` (module docstring); the
        loads are continuous through $v_y = 0$.

    ??? cite "References"

        - D. Ju, "Modeling of a Wind Turbine Rotor-Blade System and its Applications",
          PhD thesis, University of Calgary, 2017, doi:10.11575/PRISM/26945.
        - S. A. Ning, "A simple solution method for the blade element momentum equations
          with guaranteed convergence", Wind Energy 17(9), 1327-1345, 2014.
    """
    s, shape, fixed0, radius0, finite = _section_inputs(turbine, vx, vy, pitch, options)
    tile = lambda v: jnp.broadcast_to(v, shape).reshape(-1)  # noqa: E731
    radius, chord = s.radius, s.chord
    solved = solver.inflow_angle(s)
    phi_m, status = solved[0], solved[1]
    ind = solved[3] if len(solved) > 3 else _evaluate(phi_m, s)
    u, v, w, status = _induced_velocities(s, phi_m, ind, status)
    ok = status == SectionStatus.successful
    # no physical solution: the geometric inflow angle, no induction (evaluated only when a
    # section needs it)
    if len(solved) > 2 and solved[2] is not None:  # the solver evaluated the geometric angle already
        ind = jax.tree_util.tree_map(lambda a, b: jnp.where(ok, a, b), ind, solved[2])
    else:
        # (the geometric angle kept eps from 0, as the bracket's evaluation of it)
        phi_geom = jnp.clip(jnp.arctan2(s.vx, s.vy), _EPS_PHI, jnp.pi - _EPS_PHI)
        ind = jax.lax.cond(jnp.all(ok), lambda: ind, lambda: _evaluate(jnp.where(ok, phi_m, phi_geom), s))
    phi, alpha, cl, cd, loss = ind.phi, ind.alpha, ind.cl, ind.cd, ind.loss
    if options.end_nodes == "aerodyn":
        # AeroDyn's fixed inductions a = 1, a' = 0: phi = atan2(0, vy), i.e. the mirrored
        # inflow angle 0
        fixed = tile(fixed0)
        phi_f, alpha_f, cl_f, cd_f = _airfoil(s, jnp.zeros_like(s.vx))
        u, v, w = jnp.where(fixed, s.vx, u), jnp.where(fixed, 0.0, v), jnp.where(fixed, s.vy, w)
        phi, alpha = jnp.where(fixed, phi_f, phi), jnp.where(fixed, alpha_f, alpha)
        cl, cd, loss = jnp.where(fixed, cl_f, cl), jnp.where(fixed, cd_f, cd), jnp.where(fixed, 0.0, loss)
        status = jnp.where(fixed, SectionStatus.successful, status)
        radius = tile(radius0)
    pn, pt = blade_element_loads(turbine.environment.air_density, chord, w, phi, cl, cd)
    # true-frame induced velocities and factors
    u_true, v_true = s.sx * u, s.sy * v
    out = SectionSolution(
        radius=radius,
        inflow_angle=phi,
        angle_of_attack=alpha,
        axial_induction=jnp.where(s.vx > 0, u / jnp.where(s.vx > 0, s.vx, 1.0), 0.0),
        tangential_induction=jnp.where(s.vy > 0, v / jnp.where(s.vy > 0, s.vy, 1.0), 0.0),
        axial_induced_velocity=u_true,
        tangential_induced_velocity=v_true,
        cl=cl,
        cd=cd,
        loss_factor=loss,
        relative_speed=w,
        normal_load=pn,
        tangential_load=pt,
        status=jnp.where(finite, status, SectionStatus.non_finite_input),
    )
    return jax.tree_util.tree_map(lambda x: x.reshape(shape), out)


def _induced_velocities(s: _Sections, phi, ind: _Induction, status):
    """Induced velocities ``u``, ``v`` (m/s) and relative speed ``W`` (m/s) of the root
    ``phi`` (mirrored frame), and the status with physical validity judged.

    At a root ``tan(phi) = vx (1 - a) / (vy (1 + a'))``, so ``W`` is taken from
    ``W sin(phi) = vx (1 - a)`` where ``|sin(phi)| >= |cos(phi)|`` (finite as
    ``a' -> inf`` for a parked rotor) and from ``W cos(phi) = vy (1 + a')`` elsewhere
    (finite as ``a -> inf`` in hover); then ``u = vx - W sin(phi)``, ``v = W cos(phi) - vy``.
    Without a physical solution: ``u = v = 0``, ``W = |(vx, vy)|``. ``ind``: the residual's
    terms at ``phi``."""
    sphi, cphi = jnp.sin(phi), jnp.cos(phi)
    use_axial = jnp.abs(sphi) >= jnp.abs(cphi)
    # each branch sees only its own, finite, factor (a NaN in the unused branch would
    # still poison the gradient through jnp.where)
    w_axial = s.vx * (1.0 - jnp.where(use_axial, ind.a, 0.0)) / jnp.where(use_axial, sphi, 1.0)
    w_tangential = s.vy * (1.0 + jnp.where(use_axial, 0.0, ind.ap)) / jnp.where(use_axial, 1.0, cphi)
    w = jnp.where(use_axial, w_axial, w_tangential)
    u = s.vx - w * sphi
    v = w * cphi - s.vy
    w0 = jnp.sqrt(s.vx**2 + s.vy**2)
    limit = INDUCED_VELOCITY_LIMIT * w0
    valid = jnp.isfinite(w) & (w >= 0.0) & (jnp.abs(u) <= limit) & (jnp.abs(v) <= limit)
    found = status == SectionStatus.successful
    status = jnp.where(found & ~valid, SectionStatus.inadmissible, status)
    ok = status == SectionStatus.successful
    return jnp.where(ok, u, 0.0), jnp.where(ok, v, 0.0), jnp.where(ok, w, w0), status
