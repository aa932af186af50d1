r"""Steady blade element momentum theory at the blade sections (thesis ch. 2.1).

For each section, given the local relative inflow (axial ``vx`` through the rotor, positive
downwind; tangential ``vy`` from the blade's rotation, positive for normal rotation), solve
for the axial and tangential induction ``a``, ``a'`` and the inflow angle ``phi``:

    tan(phi) = vx (1 - a) / (vy (1 + a'))                               (thesis Eq. 2.25/2.26)

with the blade-element loads balancing the annular momentum, including the Prandtl tip and
hub losses and Buhl's high-induction correction (Eqs. 2.39-2.47). ``vx`` and ``vy`` are
the *total* relative velocity (wind, shear, turbulence, blade motion): the induction
factors multiply the whole of them, as in AeroDyn 15 and CCBlade. Thesis Eq. 2.26 applies
the induction to the wind part only and adds the blade velocities afterwards; the two
differ by ``a * V_op`` (and ``a' * V_ip``), second order in small blade motion.

Two solvers:

* :class:`InflowAngleBracket` (default): Ning's one-equation residual in ``phi`` (S. A. Ning,
  "A simple solution method for the blade element momentum equations with guaranteed
  convergence", Wind Energy 17, 2014), bracketed in (0, pi/2], [-pi/4, 0) (propeller
  brake) or [pi/2, pi) and solved by Chandrupatla's method: guaranteed convergence.
* :class:`FixedPointInduction`: the thesis' iteration on ``(a, a')`` (Fig. 2.4), not
  guaranteed to converge (an optional relaxation factor helps).

Gradients through either solve use the implicit function theorem (``optimistix``
``ImplicitAdjoint``), not unrolled iterations.

Sign handling. The residual is written for ``vx >= 0, vy >= 0``. Other quadrants
(reversed flow, a rotor turning backwards) are mapped onto it by mirroring: with
``s_x = sign(vx)``, ``s_y = sign(vy)`` the mirrored section sees ``|vx|, |vy|``, the
inflow angle ``phi' `` with ``phi = atan2(s_x sin(phi'), s_y cos(phi'))``, and a mirrored
polar ``c_l' = s_x s_y c_l``, ``c_d' = c_d``; the momentum balance is then the standard
one. Zero rotor speed (``vy = 0``: parked or start-up) is the limit ``phi -> pi/2`` and
needs no special case, because the residual below is multiplied through by ``vy`` and by
the loss factor ``F``:

    R(phi) = vy F sin(phi) / (1 - a) - vx cos(phi) (F - F k')         (windmill, phi > 0)
    R(phi) = vy sin(phi) (F - F k) - vx cos(phi) (F - F k')           (propeller brake, phi < 0)

with ``F k = sigma' c_n / (4 sin^2 phi)``, ``F k' = sigma' c_t / (4 sin(phi) cos(phi))``
(Ning 2014, Eqs. 20-28, times ``F vy``); both stay finite where ``F -> 0`` or ``vy = 0``.
"""

from __future__ import annotations

import abc

import equinox as eqx
import jax
import jax.numpy as jnp
import lineax as lx
import optimistix as optx
from jaxtyping import Array, Bool, Float, Int

from .._validate import InputError
from ..numerics import Chandrupatla, first_point
from ..turbine.airfoil import PolarTable
from ..turbine.model import Turbine
from .losses import BUHL_SWITCH_K, axial_induction, axial_induction_from_thrust, prandtl_hub_loss, prandtl_tip_loss

END_NODES = ("ccblade", "aerodyn")
_EPS_PHI = 1e-6  # rad: bracket ends stay this far from phi = 0 and phi = pi (Ning 2014)
_TINY = 1e-300


class BEMOptions(eqx.Module):
    """Which corrections enter the induction (all static switches).

    Attributes:
        tip_loss: Prandtl tip loss (Eq. 2.39).
        hub_loss: Prandtl hub loss (Eq. 2.40).
        high_induction: Buhl's correction above a = 0.4 (Eqs. 2.42-2.43); off = plain
            momentum theory everywhere.
        drag_in_induction: include c_d in the normal/tangential coefficients that drive the
            induction (the thesis does, Eqs. 2.44-2.45; CCBlade ``usecd``; AeroDyn
            ``AIDrag``/``TIDrag``). Drag always enters the loads.
        wake_rotation: tangential induction a' (off: a' = 0).
        end_nodes: how blade nodes on the hub or tip radius (where the loss factor F is 0)
            are treated. ``"ccblade"`` (default, CCBlade): such a node is moved 1 % of the
            span inward and the loads are integrated over ``[r_hub, nodes, r_tip]`` with zero
            load at both ends. ``"aerodyn"`` (AeroDyn 15, for comparisons with OpenFAST): the
            nodes stay where they are; at a node whose tip- (or hub-) loss constant is 0
            AeroDyn fixes the inductions to ``a = 1, a' = 0`` (``BEMTU_InductionWithResidual``,
            ``FixedInductions``), so the node sees only the in-plane velocity at ``phi = 0``
            and carries the loads of the angle of attack ``-theta`` (for the WindPACT deck at
            pitch 15 deg, -2.3 kN/m normal and -0.5 kN/m tangential at the tip); the loads are
            integrated over the nodes only (AeroDyn's line2 load mesh).
    """

    tip_loss: bool = eqx.field(static=True, default=True)
    hub_loss: bool = eqx.field(static=True, default=True)
    high_induction: bool = eqx.field(static=True, default=True)
    drag_in_induction: bool = eqx.field(static=True, default=True)
    wake_rotation: bool = eqx.field(static=True, default=True)
    end_nodes: str = eqx.field(static=True, default="ccblade")

    def __check_init__(self):
        if self.end_nodes not in END_NODES:
            raise InputError(f"BEMOptions.end_nodes: one of {END_NODES}, got {self.end_nodes!r}")


class _Sections(eqx.Module):
    """Per-section inputs of the induction problem, in the mirrored (vx, vy >= 0) frame."""

    radius: Float[Array, " n"]
    chord: Float[Array, " n"]
    theta: Float[Array, " n"]  # twist + pitch, rad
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
    """A method to solve the BEM equations of every section for the inflow angle."""

    @abc.abstractmethod
    def inflow_angle(self, s: _Sections) -> tuple[Float[Array, " n"], Bool[Array, " n"]]:
        """Mirrored-frame inflow angle per section and whether each converged."""


class InflowAngleBracket(AbstractInductionSolver):
    """Bracketed root of Ning's residual in the inflow angle (guaranteed convergence).

    The bracket is chosen per section as in CCBlade: (eps, pi/2] if the residual changes
    sign there (windmill and high-induction states), else [-pi/4, -eps) (propeller brake),
    else [pi/2, pi - eps). The main bracket is first narrowed by scanning it on
    ``n_scan`` equal sub-intervals (one vectorised evaluation) and keeping the first with a
    sign change, i.e. the root of smallest inflow angle where several exist (AeroDyn
    searches from the low end as well; CCBlade's Brent search may land on another). A section with no sign change in any of them (no physical
    solution, e.g. no wind and no rotation) gets the geometric inflow angle with zero
    induction and ``converged = False``.

    Attributes:
        rtol, atol: tolerances on phi (rad).
        max_steps: iteration cap of the root finder.
        n_scan: sub-intervals of the initial scan of the main bracket.
        residual_rtol: also stop where ``|R(phi)| <= residual_rtol (|vx| + |vy|)`` (the
            residual is a velocity of that scale; this is round-off level).
    """

    rtol: float = 4.0 * float(jnp.finfo(jnp.float64).eps)
    atol: float = 1e-13
    max_steps: int = eqx.field(static=True, default=100)
    n_scan: int = eqx.field(static=True, default=4)
    residual_rtol: float = 1e-13

    def inflow_angle(self, s):
        eps = _EPS_PHI
        half_pi = 0.5 * jnp.pi
        # the main bracket (eps, pi/2] is scanned on a grid, in one vectorised evaluation,
        # and the root finder starts from the first sub-interval with a sign change (the
        # root of smallest inflow angle): a bracket n_scan times narrower saves iterations
        # of the (much more expensive per evaluation) root-finding loop.
        grid = jnp.linspace(eps, half_pi, self.n_scan + 1)
        f_grid = jax.vmap(lambda p: _evaluate(jnp.full_like(s.vx, p), s).residual)(grid)  # (n_scan + 1, n)
        change = f_grid[:-1] * f_grid[1:] <= 0
        k = jnp.argmax(change, axis=0)
        in_main = jnp.any(change, axis=0)
        cols = jnp.arange(s.vx.shape[0])
        lo_main, hi_main = grid[k], grid[k + 1]
        f_lo_main, f_hi_main = f_grid[k, cols], f_grid[k + 1, cols]
        f_half = f_grid[-1]
        points = jnp.array([-0.25 * jnp.pi, -eps, jnp.pi - eps])
        f2, f3, f4 = (_evaluate(jnp.full_like(s.vx, p), s).residual for p in points)
        in_brake = (f2 < 0) & (f3 > 0)
        in_high = f_half * f4 <= 0
        lower = jnp.where(in_main, lo_main, jnp.where(in_brake, -0.25 * jnp.pi, half_pi))
        upper = jnp.where(in_main, hi_main, jnp.where(in_brake, -eps, jnp.pi - eps))
        f_lower = jnp.where(in_main, f_lo_main, jnp.where(in_brake, f2, f_half))
        f_upper = jnp.where(in_main, f_hi_main, jnp.where(in_brake, f3, f4))
        bracketed = in_main | in_brake | in_high
        phi_geom = jnp.arctan2(s.vx, s.vy)
        lower = jnp.where(bracketed, lower, phi_geom - 1.0)
        upper = jnp.where(bracketed, upper, phi_geom + 1.0)
        # the unbracketed fallback solves phi - phi_geom = 0
        f_lower = jnp.where(bracketed, f_lower, -1.0)
        f_upper = jnp.where(bracketed, f_upper, 1.0)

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
        converged = bracketed & (sol.result == optx.RESULTS.successful)
        return sol.value, converged


class FixedPointInduction(AbstractInductionSolver):
    """The thesis' fixed-point iteration on (a, a') (Fig. 2.4).

    From (a, a'): phi from Eq. 2.25, alpha, c_l, c_d, F (Eq. 2.41), the local thrust
    coefficient C_T = sigma' (1 - a)^2 c_n / sin^2(phi) (Eq. 2.47 without the stray
    "1 +" of the extracted text), then a from Eq. 2.43 (Buhl) if C_T > 0.96 F, else
    Eq. 2.44 (momentum), and a' from Eq. 2.45. Optional under-relaxation
    a <- a + w (a_new - a). Not guaranteed to converge; ``converged`` says.

    Attributes:
        rtol, atol: tolerances on (a, a').
        max_steps: iteration cap.
        relaxation: w in (0, 1].
        initial_induction: starting a (thesis: anything in 0..0.4); a' starts at 0.
    """

    rtol: float = 1e-12
    atol: float = 1e-12
    max_steps: int = eqx.field(static=True, default=500)
    relaxation: float = 1.0
    initial_induction: float = 0.3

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
        return phi, jnp.broadcast_to(ok, phi.shape)


class SectionSolution(eqx.Module):
    """BEM solution per blade section (shapes (n,)).

    Attributes:
        radius: analysis radius, m.
        inflow_angle: phi, rad, between the relative wind and the rotor plane.
        angle_of_attack: alpha = phi - twist - pitch, rad.
        axial_induction: a. tangential_induction: a'.
        cl, cd: polar coefficients at alpha.
        loss_factor: F = F_tip F_hub.
        relative_speed: W, m/s.
        normal_load: force per unit span normal to the rotor plane (downwind +), N/m.
        tangential_load: force per unit span in the rotor plane, in the direction of
            rotation +, N/m.
        converged: whether the induction solve converged at this section.
    """

    radius: Float[Array, " n"]
    inflow_angle: Float[Array, " n"]
    angle_of_attack: Float[Array, " n"]
    axial_induction: Float[Array, " n"]
    tangential_induction: Float[Array, " n"]
    cl: Float[Array, " n"]
    cd: Float[Array, " n"]
    loss_factor: Float[Array, " n"]
    relative_speed: Float[Array, " n"]
    normal_load: Float[Array, " n"]
    tangential_load: Float[Array, " n"]
    converged: Bool[Array, " n"]


def blade_element_loads(air_density, chord, relative_speed, inflow_angle, cl, cd):
    """Loads per unit span of a blade element (thesis Eqs. 2.33-2.34), N/m:

        p_n = 1/2 rho W^2 c (c_l cos(phi) + c_d sin(phi))     (normal to the rotor plane, downwind +)
        p_t = 1/2 rho W^2 c (c_l sin(phi) - c_d cos(phi))     (in the plane, direction of rotation +)

    Args: air density kg/m^3, chord m, relative speed W m/s, inflow angle phi rad, c_l, c_d
    (broadcasting). Returns ``(p_n, p_t)``.
    """
    q_c = 0.5 * air_density * relative_speed**2 * chord
    sphi, cphi = jnp.sin(inflow_angle), jnp.cos(inflow_angle)
    return q_c * (cl * cphi + cd * sphi), q_c * (cl * sphi - cd * cphi)


def section_radius(turbine: Turbine, options: BEMOptions = BEMOptions()) -> Float[Array, " n"]:
    """Radii (m) at which the BEM is evaluated: the AeroDyn node radii. With
    ``options.end_nodes == "ccblade"`` (default) an end node lying exactly on the hub or tip
    radius (where F = 0 and BEM is singular) is moved inward to 1 % of the span from that
    end, as CCBlade does (chord and twist stay those of the node); with ``"aerodyn"`` the
    nodes stay (:class:`BEMOptions`)."""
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
    """Radii (m) over which section loads are integrated along the span (linear between
    them): ``[r_hub, sections, r_tip]`` with ``end_nodes="ccblade"``, the sections alone with
    ``"aerodyn"``. Pair with :func:`loads_at_load_radii`."""
    r = section_radius(turbine, options)
    if options.end_nodes == "aerodyn":
        return r
    rotor = turbine.rotor
    return jnp.concatenate([jnp.reshape(rotor.hub_radius, (1,)), r, jnp.reshape(rotor.tip_radius, (1,))])


def loads_at_load_radii(loads: Float[Array, "... n"], options: BEMOptions = BEMOptions()) -> Float[Array, "... P2"]:
    """Section loads (last axis) at the :func:`load_radii`: zero added at the hub and tip
    radii with ``end_nodes="ccblade"``, unchanged with ``"aerodyn"``."""
    if options.end_nodes == "aerodyn":
        return loads
    pad = [(0, 0)] * (loads.ndim - 1) + [(1, 1)]
    return jnp.pad(loads, pad)


def solve_sections(
    turbine: Turbine,
    vx: Float[Array, " n"],
    vy: Float[Array, " n"],
    pitch: Float[Array, ""],
    *,
    options: BEMOptions = BEMOptions(),
    solver: AbstractInductionSolver = InflowAngleBracket(),
) -> SectionSolution:
    """Solve the steady BEM equations at every section of one blade.

    Args:
        turbine: the turbine (aero blade, rotor radii, air density).
        vx: relative inflow normal to the rotor plane at each section (wind minus blade
            out-of-plane velocity), m/s, shape (n,) or (B, n) for B blades at once;
            positive downwind.
        vy: relative inflow in the rotor plane (Omega r plus blade in-plane velocity
            against the rotation), m/s, shape (n,) or (B, n); positive for normal rotation.
        pitch: blade pitch, rad (positive to feather: lowers the angle of attack), scalar
            or (B,).
        options: corrections (:class:`BEMOptions`).
        solver: :class:`InflowAngleBracket` (default) or :class:`FixedPointInduction`.

    Returns:
        :class:`SectionSolution` at the radii of :func:`section_radius`, every field of the
        broadcast shape of ``vx`` and ``vy`` ((n,) or (B, n)).
    """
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
    s = _Sections(
        radius=radius,
        chord=chord,
        theta=tile(blade.twist + pitch_b),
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
    phi_m, converged = solver.inflow_angle(s)
    ind = _evaluate(phi_m, s)
    a = jnp.where(converged, ind.a, 0.0)
    ap = jnp.where(converged, ind.ap, 0.0)
    phi, alpha, cl, cd, loss = ind.phi, ind.alpha, ind.cl, ind.cd, ind.loss
    if options.end_nodes == "aerodyn":
        # AeroDyn's fixed inductions a = 1, a' = 0: phi = atan2(0, vy), i.e. the mirrored
        # inflow angle 0
        fixed = tile(fixed0)
        phi_f, alpha_f, cl_f, cd_f = _airfoil(s, jnp.zeros_like(s.vx))
        a, ap = jnp.where(fixed, 1.0, a), jnp.where(fixed, 0.0, ap)
        phi, alpha = jnp.where(fixed, phi_f, phi), jnp.where(fixed, alpha_f, alpha)
        cl, cd, loss = jnp.where(fixed, cl_f, cl), jnp.where(fixed, cd_f, cd), jnp.where(fixed, 0.0, loss)
        converged = converged | fixed
        radius = tile(radius0)
    # W = |(vx (1 - a), vy (1 + a'))| (thesis Eq. 2.27)
    w = jnp.sqrt((s.vx * (1.0 - a)) ** 2 + (s.vy * (1.0 + ap)) ** 2)
    pn, pt = blade_element_loads(turbine.environment.air_density, chord, w, phi, cl, cd)
    out = SectionSolution(
        radius=radius,
        inflow_angle=phi,
        angle_of_attack=alpha,
        axial_induction=a,
        tangential_induction=ap,
        cl=cl,
        cd=cd,
        loss_factor=loss,
        relative_speed=w,
        normal_load=pn,
        tangential_load=pt,
        converged=converged,
    )
    return jax.tree_util.tree_map(lambda v: v.reshape(shape), out)
