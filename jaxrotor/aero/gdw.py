r"""Generalized dynamic wake (GDW) inflow: the Peters-He finite-state wake model (thesis
ch. 2.2, Eqs. 2.57-2.84; Peters & He 1991/1995; Suzuki 2000; AeroDyn 14 ``AeroSubs.f90``,
subroutines ``infinit``, ``infdist``, ``LMATRIX``, ``FGAMMA``, ``HFUNC``, ``xphi``,
``GetRM``/``GetPhiLq``, ``VINDINF``).

The axial induced velocity over the rotor disc (positive *upwind*, i.e. opposing the wind,
the sign of $a U$ in BEM) is expanded as (thesis Eq. 2.60/2.63)

$$w(r, \psi, t) = \sum_{(m, n)} \phi_n^m(r / R) \left[a_n^m(t) \cos(m \psi) + b_n^m(t) \sin(m \psi)\right]$$

on the thesis' 10-state truncation (:data:`THESIS_STATES`): cosine states $(m, n)$ =
(0,1), (0,3), (1,2), (1,4), (2,3), (3,4) and sine states (1,2), (1,4), (2,3), (3,4)
(AeroDyn 14 ``MRvector``/``NJvector``).

**States are dimensional.** Here $a_n^m, b_n^m$ are in m/s: $a = \Omega R \alpha$ with
the thesis' nondimensional $\alpha_n^m$ (normalised by the tip speed) and with the sign
flipped (the thesis/helicopter convention is positive downwind with loads positive
upwind; AeroDyn 14 flips both signs in ``infdist`` and ``VINDINF``). The thesis'
state equation (Eqs. 2.64-2.65) in nondimensional time $\hat t = \Omega t$

$$[M] \frac{d\{\alpha\}}{d\hat t} + [V][L]^{-1} \{\alpha\} = \frac{1}{2} \{\tau\}$$

becomes, with $a = \Omega R \alpha$, $d/d\hat t = (1/\Omega)\, d/dt$ (constant rotor
speed), $V_{dim} = \Omega R V$ and the load forcing $g = \Omega^2 R^2 \tau$:

$$[M] \frac{d\{a\}}{dt} = \frac{1}{R} \left(\frac{1}{2} \{g\} - [V_{dim}][L]^{-1} \{a\}\right) \qquad \text{(m/s}^2\text{)}$$

which has no $1/\Omega$: it stays regular at zero rotor speed (parked, start-up), unlike
the nondimensional form. The two forms differ only by an $\dot\Omega$ term when the rotor
speed varies (the thesis' states are then re-normalised by the instantaneous tip speed).
:func:`to_thesis_states` / :func:`from_thesis_states` convert.

Pieces (all pure, jit/vmap/grad-safe, no Python control flow on traced values):

* :func:`shape_functions` $\phi_n^m$ (Eqs. 2.61-2.62), :func:`apparent_mass` (Eqs.
  2.66-2.67), :func:`inflow_gain_matrix` $L(X)$ (Eqs. 2.68-2.75), :func:`flow_parameters`
  (Eqs. 2.76-2.81), :func:`load_forcing` / :func:`pressure_coefficients` (Eqs.
  2.82-2.84), :func:`state_derivative` (Eqs. 2.64-2.65), :func:`induced_velocity` (Eq.
  2.63), :func:`equilibrium_states` (steady solution).
* The Fig. 2.5 procedure: :func:`initial_states` (from the BEMT loads),
  :func:`gdw_section_loads` (element loads with the GDW induced velocity and the state
  derivative), with the fallback to BEMT of :class:`GDWOptions`.

Deviations from the extracted thesis text (checked against Peters & He and AeroDyn 14):

* Eq. 2.61: the denominator is $(q - m)!!\,(q + m)!!\,(n - q - 1)!!$ (the extracted text
  lost the $!!$ of $(q + m)$). Sum over $q = m, m+2, \dots, n-1$.
* Eq. 2.73: $[(j - n)^2 - 1]$ in the denominator (thesis' erratum, as AeroDyn 14
  ``FGAMMA``); numerator $2 \sqrt{(2n+1)(2j+1)}$, denominator
  $\sqrt{H_n^m H_j^r}\,(j+n)(j+n+2)\,[(j-n)^2-1]$ (the extracted fraction bars are lost).
* Eq. 2.74 holds for $r + m$ *odd* and $|j - n| = 1$ (the extracted text says even).
* Eq. 2.69/2.70 are written for $r > 0$; for $r = 0$ Eq. 2.68 ($X^m \Gamma$).
* Eq. 2.72: $X = \tan(\chi/2) = \mu / (V_T + |\lambda|)$; evaluated with the total inflow
  $\lambda$ including the induced part (AeroDyn 14: ``tan(atan(mu/lambda)/2)``).
* Eq. 2.78: $V = (\mu^2 + (\lambda - \lambda_m) \lambda) / V_T$ in this file's sign (the
  thesis' $\lambda + \lambda_m$ with its downwind-positive $\lambda_m < 0$); Eq. 2.79:
  $\lambda = \lambda_f - \lambda_m$. The (0,1) row uses $V_T$ (Eq. 2.76; this is what
  makes the steady (0,1) balance exactly momentum theory, $T = 2 \rho A \lambda_m V_T$).
* Eq. 2.82-2.84: $L_i^q$ is the element force, here ``normal_load`` $\times\, dr$ with the
  trapezoidal weights of :func:`element_widths` (zero load at hub and tip, as the
  system's thrust integral).
* Eq. 2.63's azimuth: $\psi$ is measured in the rotor plane from the direction toward
  which the in-plane wind blows (the downstream side of the skewed wake), as Peters-He
  and AeroDyn 14 ``WindAzimuthZero``; for axial flow ($X = 0$) any origin gives the same
  loads, as long as the forcing and the induced velocity use the same one.

??? cite "References"

    - D. Ju, "Modeling of a Wind Turbine Rotor-Blade System and its Applications", PhD
      thesis, University of Calgary, 2017, doi:10.11575/PRISM/26945.
    - D. A. Peters, C. J. He, "Correlation of measured induced velocities with a
      finite-state wake model", Journal of the American Helicopter Society 36(3), 1991.
    - D. A. Peters, C. J. He, "Finite state induced flow models. Part II:
      Three-dimensional rotor disk", Journal of Aircraft 32(2), 1995.
    - A. Suzuki, "Application of dynamic inflow theory to wind turbine rotors", PhD
      thesis, University of Utah, 2000.
    - P. J. Moriarty and A. C. Hansen, "AeroDyn theory manual", NREL/TP-500-36881, 2005
      (the generalized dynamic wake of AeroDyn 14).
"""

from __future__ import annotations

import functools
import math

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Bool, Float

from .. import _validate as check
from ..turbine import Turbine
from ._bem import (AbstractInductionSolver, BEMOptions, InflowAngleBracket, SectionSolution, SectionStatus,
                   blade_element_loads, section_radius, solve_sections)

__all__ = [
    "THESIS_STATES",
    "FlowParameters",
    "GDWLoads",
    "GDWOptions",
    "StateSet",
    "apparent_mass",
    "element_widths",
    "equilibrium_states",
    "flow_parameters",
    "from_thesis_states",
    "gamma_matrix",
    "gdw_section_loads",
    "h_coefficient",
    "induced_velocity",
    "inflow_gain_matrix",
    "initial_states",
    "load_forcing",
    "mean_induced_velocity",
    "pressure_coefficients",
    "shape_function",
    "shape_functions",
    "state_derivative",
    "to_thesis_states",
]

_SQRT3 = math.sqrt(3.0)


# --------------------------------------------------------------------------------------
# the state set (static)


class StateSet(eqx.Module):
    r"""Which $(m, n)$ harmonics are kept (static: no array leaves).

    The state vector is ``[cosine states..., sine states...]``.

    Attributes:
        cos_mn: the cosine states, a tuple of ``(m, n)`` with $0 \le m < n$, $n + m$ odd;
            the first must be (0, 1) (it carries the mean induced velocity, Eq. 2.81).
        sin_mn: the sine states, ``(m, n)`` as for ``cos_mn`` with $m > 0$.

    Raises:
        InputError: a state breaks these rules.
    """

    cos_mn: tuple = eqx.field(static=True)
    sin_mn: tuple = eqx.field(static=True)

    def __check_init__(self):
        owner = "StateSet"
        for name, group in (("cos_mn", self.cos_mn), ("sin_mn", self.sin_mn)):
            for mn in group:
                m, n = mn
                if not (isinstance(m, int) and isinstance(n, int) and 0 <= m < n and (n + m) % 2 == 1):
                    raise check.InputError(f"{owner}.{name}: (m, n) needs 0 <= m < n, n + m odd, got {mn!r}")
                if name == "sin_mn" and m == 0:
                    raise check.InputError(f"{owner}.sin_mn: sine states need m > 0, got {mn!r}")
        if not self.cos_mn or tuple(self.cos_mn[0]) != (0, 1):
            raise check.InputError(f"{owner}.cos_mn: the first cosine state must be (0, 1), got {self.cos_mn!r}")

    @property
    def n_cos(self) -> int:
        """Number of cosine states."""
        return len(self.cos_mn)

    @property
    def size(self) -> int:
        """Number of states $S$."""
        return len(self.cos_mn) + len(self.sin_mn)

    @property
    def m(self) -> tuple:
        """Azimuthal harmonic $m$ of every state, a tuple of length $S$."""
        return tuple(m for m, _ in self.cos_mn + self.sin_mn)

    @property
    def n(self) -> tuple:
        """Radial index $n$ of every state, a tuple of length $S$."""
        return tuple(n for _, n in self.cos_mn + self.sin_mn)

    @property
    def is_sine(self) -> tuple:
        """Whether each state is a sine state, a tuple of length $S$."""
        return (False,) * len(self.cos_mn) + (True,) * len(self.sin_mn)


THESIS_STATES = StateSet(
    cos_mn=((0, 1), (0, 3), (1, 2), (1, 4), (2, 3), (3, 4)),
    sin_mn=((1, 2), (1, 4), (2, 3), (3, 4)),
)
"""The thesis' (and AeroDyn 14's) 10 states: 6 cosine, 4 sine."""


# --------------------------------------------------------------------------------------
# constants: double factorials, H, Gamma, shape-function coefficients (numpy, static)


def _dfact(k: int) -> int:
    """Double factorial ``k!!``, with ``0!! = (-1)!! = 1``."""
    if k < -1:
        raise ValueError(f"double factorial of {k}")
    out = 1
    while k > 1:
        out *= k
        k -= 2
    return out


def h_coefficient(m: int, n: int) -> float:
    r"""The coefficient $H_n^m$ (thesis Eq. 2.62/2.67).

    $$H_n^m = \frac{(n+m-1)!!\,(n-m-1)!!}{(n+m)!!\,(n-m)!!}$$

    Args:
        m: azimuthal harmonic.
        n: radial index.

    Returns:
        $H_n^m$.
    """
    return _dfact(n + m - 1) * _dfact(n - m - 1) / (_dfact(n + m) * _dfact(n - m))


def _gamma(r: int, j: int, m: int, n: int) -> float:
    """Gamma_{jn}^{rm} (thesis Eqs. 2.73-2.75 with the erratum; AeroDyn 14 ``FGAMMA``).
    Row (r, j) = the induced-velocity state, column (m, n) = the pressure state."""
    hh = math.sqrt(h_coefficient(m, n) * h_coefficient(r, j))
    if (r + m) % 2 == 0:
        sign = (-1.0) ** ((n + j - 2 * r) // 2)
        return sign * 2.0 * math.sqrt((2 * n + 1) * (2 * j + 1)) / (hh * (j + n) * (j + n + 2) * ((j - n) ** 2 - 1))
    if abs(j - n) == 1:
        return math.pi / 2.0 * math.copysign(1.0, r - m) / (hh * math.sqrt((2 * n + 1) * (2 * j + 1)))
    return 0.0


def _shape_coefficients(m: int, n: int) -> np.ndarray:
    """Polynomial coefficients c_q (power q = 0..n-1) of phi_n^m (thesis Eq. 2.61)."""
    c = np.zeros(n)
    for q in range(m, n, 2):
        c[q] = (-1.0) ** ((q - m) // 2) * _dfact(n + q) / (_dfact(q - m) * _dfact(q + m) * _dfact(n - q - 1))
    return c * math.sqrt((2 * n + 1) * h_coefficient(m, n))


@functools.lru_cache(maxsize=None)
def _tables(states: StateSet):
    """numpy constants of a state set: shape coefficients (S, nmax), K (S,), Gamma (S, S),
    and the exponent/sign tables of the L matrix."""
    mm, nn, sine = states.m, states.n, states.is_sine
    s = states.size
    nmax = max(nn)
    coef = np.zeros((s, nmax))
    for i, (m, n) in enumerate(zip(mm, nn)):
        coef[i, :n] = _shape_coefficients(m, n)
    k = np.array([2.0 / math.pi * h_coefficient(m, n) for m, n in zip(mm, nn)])
    gam = np.zeros((s, s))
    for i in range(s):  # row: (r, j)
        for c in range(s):  # column: (m, n)
            if sine[i] == sine[c]:
                gam[i, c] = _gamma(mm[i], nn[i], mm[c], nn[c])
    # L(X) = sum_k X^k lpoly[k] (Eqs. 2.68-2.70 as a polynomial in X)
    pmax = 2 * max(mm)
    lpoly = np.zeros((pmax + 1, s, s))
    for i, r in enumerate(mm):
        for c, m in enumerate(mm):
            if gam[i, c] == 0.0:
                continue
            if r == 0:
                lpoly[m, i, c] += gam[i, c]
            else:
                sgn = (-1.0) ** min(r, m) * (-1.0 if sine[i] else 1.0)
                lpoly[abs(m - r), i, c] += gam[i, c]
                lpoly[m + r, i, c] += sgn * gam[i, c]
    return coef, k, gam, lpoly, np.linalg.inv(lpoly[0])  # the last: L(0)^-1


# --------------------------------------------------------------------------------------
# shape functions, M, L


def shape_function(r_hat: Float[Array, "..."], m: int, n: int) -> Float[Array, "..."]:
    r"""Radial shape function (thesis Eq. 2.61; AeroDyn 14 ``phis``/``xphi``).

    $$\phi_n^m(r) = \sqrt{(2n+1) H_n^m} \sum_{q=m,m+2,\dots}^{n-1} r^q (-1)^{(q-m)/2}
    \frac{(n+q)!!}{(q-m)!!\,(q+m)!!\,(n-q-1)!!}$$

    $= \bar P_n^m(\nu) / \nu$ (normalised associated Legendre function of
    $\nu = \sqrt{1 - r^2}$); orthonormal: $\int_0^1 \phi_n^m \phi_j^m \nu r\, dr = \delta_{nj}$.

    Args:
        r_hat: radius / tip radius (dimensionless), any shape.
        m: azimuthal harmonic (a Python int).
        n: radial index (a Python int).

    Returns:
        $\phi_n^m$, shape of ``r_hat``.
    """
    c = _shape_coefficients(m, n)
    return jnp.polyval(jnp.asarray(c[::-1]), jnp.asarray(r_hat, float))


def shape_functions(r_hat: Float[Array, "..."], states: StateSet = THESIS_STATES) -> Float[Array, "... S"]:
    r"""The shape function $\phi_n^m$ of every state.

    Args:
        r_hat: radius / tip radius (dimensionless), any shape.
        states: the state set.

    Returns:
        The shape functions, shape ``r_hat.shape + (S,)``.
    """
    coef = _tables(states)[0]
    r = jnp.asarray(r_hat, float)[..., None]
    powers = r ** jnp.arange(coef.shape[1])  # (..., nmax)
    return jnp.einsum("...q,sq->...s", powers, jnp.asarray(coef))


def apparent_mass(states: StateSet = THESIS_STATES) -> Float[Array, " S"]:
    r"""Diagonal of the apparent mass matrix, $K_n^m = \frac{2}{\pi} H_n^m$ (thesis Eqs.
    2.66-2.67; the same for cosine and sine states).

    Args:
        states: the state set.

    Returns:
        $K_n^m$, dimensionless, shape (S,).
    """
    return jnp.asarray(_tables(states)[1])


def gamma_matrix(states: StateSet = THESIS_STATES) -> Float[Array, "S S"]:
    r"""The matrix $\Gamma_{jn}^{rm}$ (thesis Eqs. 2.73-2.75, erratum applied).

    For $r + m$ even,

    $$\Gamma_{jn}^{rm} = \frac{(-1)^{(n+j-2r)/2}\, 2 \sqrt{(2n+1)(2j+1)}}
    {\sqrt{H_n^m H_j^r}\,(j+n)(j+n+2)\,[(j-n)^2-1]};$$

    for $r + m$ odd and $|j - n| = 1$,
    $\Gamma_{jn}^{rm} = \frac{\pi}{2} \operatorname{sign}(r - m) / \big(\sqrt{H_n^m H_j^r}
    \sqrt{(2n+1)(2j+1)}\big)$; 0 otherwise.

    Args:
        states: the state set.

    Returns:
        $\Gamma$, block-diagonal in (cosine, sine), rows $(r, j)$, columns $(m, n)$,
        dimensionless, shape (S, S).
    """
    return jnp.asarray(_tables(states)[2])


def inflow_gain_matrix(x: Float[Array, ""], states: StateSet = THESIS_STATES) -> Float[Array, "S S"]:
    r"""The inflow gain matrix $L$ (thesis Eqs. 2.68-2.71), block-diagonal (cosine, sine).

    $$[L^c]_{jn}^{0m} = X^m\, \Gamma_{jn}^{0m} \qquad (r = 0)$$

    $$[L^c]_{jn}^{rm} = \left[X^{|m-r|} + (-1)^l X^{m+r}\right] \Gamma_{jn}^{rm} \qquad (r > 0)$$

    $$[L^s]_{jn}^{rm} = \left[X^{|m-r|} - (-1)^l X^{m+r}\right] \Gamma_{jn}^{rm}, \qquad l = \min(r, m)$$

    Args:
        x: $X = \tan(\chi / 2)$ of the wake skew angle $\chi$ (0 for axial flow), in
            $[0, 1)$.
        states: the state set.

    Returns:
        $L$, dimensionless, shape (S, S).
    """
    lpoly = _tables(states)[3]
    x = jnp.asarray(x, float)
    xp = jnp.stack([x**k for k in range(lpoly.shape[0])], axis=-1)
    return jnp.einsum("...k,kij->...ij", xp, jnp.asarray(lpoly))


# --------------------------------------------------------------------------------------
# flow parameters


def mean_induced_velocity(states_vec: Float[Array, " S"], l_matrix: Float[Array, "S S"]) -> Float[Array, ""]:
    r"""Momentum-theory mean induced velocity (thesis Eq. 2.81), positive upwind.

    $$\lambda_m = \frac{2}{\sqrt 3} \left[L^{-1} a\right]_{(0,1)}$$

    Args:
        states_vec: the states $a$, m/s, shape (S,).
        l_matrix: $L$ (:func:`inflow_gain_matrix`), shape (S, S).

    Returns:
        $\lambda_m$, m/s.
    """
    return 2.0 / _SQRT3 * jnp.linalg.solve(l_matrix, states_vec)[0]


class FlowParameters(eqx.Module):
    r"""Flow parameters of thesis Eqs. 2.72 and 2.76-2.80, dimensional (m/s).

    Attributes:
        total: $V_T = \sqrt{\mu^2 + \lambda^2}$ (Eq. 2.77), m/s, floored at 1e-6 m/s.
        mass_flow: $V = (\mu^2 + (\lambda - \lambda_m) \lambda) / V_T$ (Eq. 2.78), m/s,
            floored at $10^{-3} V_T$ (it reaches 0 at $a = 1/2$ in axial flow, where GDW
            is not valid).
        x: $X = \tan(\chi / 2) = \mu / (V_T + |\lambda|)$ (Eq. 2.72), dimensionless.
        diagonal: $[V]$ of Eq. 2.76 as its diagonal, m/s, shape (S,): $V_T$ for (0,1),
            $V$ for the rest.
    """

    total: Float[Array, ""]
    mass_flow: Float[Array, ""]
    x: Float[Array, ""]
    diagonal: Float[Array, " S"]


def flow_parameters(
    wind_normal, wind_inplane, lambda_m, states: StateSet = THESIS_STATES
) -> FlowParameters:
    r"""Flow parameters (thesis Eqs. 2.72, 2.76-2.80) with $\lambda = U_n - \lambda_m$.

    Args:
        wind_normal: the rotor-normal wind $U_n = U \cos\chi_w$ ($\lambda_f$, Eq. 2.80,
            times $\Omega R$), m/s.
        wind_inplane: the in-plane wind magnitude $\mu$, m/s.
        lambda_m: the mean induced velocity, m/s, positive upwind.
        states: the state set.

    Returns:
        The :class:`FlowParameters`.
    """
    lam = jnp.asarray(wind_normal, float) - lambda_m
    mu = jnp.asarray(wind_inplane, float)
    vt = jnp.maximum(jnp.sqrt(mu**2 + lam**2), 1e-6)
    vm = jnp.maximum((mu**2 + (lam - lambda_m) * lam) / vt, 1e-3 * vt)
    x = mu / (vt + jnp.abs(lam))
    diag = jnp.concatenate([vt[None], jnp.broadcast_to(vm, (states.size - 1,))])
    return FlowParameters(total=vt, mass_flow=vm, x=x, diagonal=diag)


# --------------------------------------------------------------------------------------
# loads -> forcing


def element_widths(turbine: Turbine, radius=None) -> Float[Array, " n"]:
    r"""Trapezoidal quadrature weights at the BEM section radii for a load that is zero
    at the hub and tip radii (the system's thrust integral).

    $dr_i = (r_{i+1} - r_{i-1})/2$ with $r_0 = r_{hub}$, $r_{n+1} = r_{tip}$.

    Args:
        turbine: the turbine (rotor radii).
        radius: the section radii, m, shape (n,) (default: :func:`section_radius`).

    Returns:
        $dr_i$, m, shape (n,).
    """
    r = section_radius(turbine) if radius is None else radius
    ends = jnp.concatenate([jnp.reshape(turbine.rotor.hub_radius, (1,)), r,
                            jnp.reshape(turbine.rotor.tip_radius, (1,))])
    return 0.5 * (ends[2:] - ends[:-2])


def load_forcing(
    normal_load: Float[Array, "B n"],
    radius: Float[Array, " n"],
    widths: Float[Array, " n"],
    azimuth: Float[Array, " B"],
    air_density,
    tip_radius,
    states: StateSet = THESIS_STATES,
) -> Float[Array, " S"]:
    r"""Load forcing $g = \Omega^2 R^2 \tau$ of thesis Eqs. 2.82-2.84.

    $$g_n^{mc} = \frac{1}{\pi \rho R^2} \sum_q \sum_i F_i^q\, \phi_n^m(r_i/R) \cos(m \psi_q) \qquad (m > 0)$$

    $$g_n^{ms} = \frac{1}{\pi \rho R^2} \sum_q \sum_i F_i^q\, \phi_n^m(r_i/R) \sin(m \psi_q)$$

    $$g_n^{0c} = \frac{1}{2 \pi \rho R^2} \sum_q \sum_i F_i^q\, \phi_n^0(r_i/R) \qquad \text{(Eq. 2.84)}$$

    with the element force $F_i^q$ = ``normal_load[q, i] * widths[i]`` (N; positive
    downwind, i.e. the thrust of a windmill; the thesis' helicopter sign is the opposite,
    absorbed in the state sign, see the module docstring).

    Args:
        normal_load: force per unit span normal to the rotor plane, N/m, shape (B, n).
        radius: section radii $r_i$, m, shape (n,).
        widths: quadrature widths (:func:`element_widths`), m, shape (n,).
        azimuth: blade azimuths $\psi_q$ (module docstring for the origin), rad, shape (B,).
        air_density: $\rho$, kg/m^3.
        tip_radius: $R$, m.
        states: the state set.

    Returns:
        $g$, m^2/s^2, shape (S,).
    """
    phi = shape_functions(radius / tip_radius, states)  # (n, S)
    mm = jnp.asarray(states.m, float)
    psi = jnp.asarray(azimuth, float)[:, None] * mm  # (B, S)
    harm = jnp.where(jnp.asarray(states.is_sine), jnp.sin(psi), jnp.cos(psi))
    harm = jnp.where(mm == 0, 0.5, 1.0) * harm
    f = jnp.einsum("bi,is,bs->s", normal_load * widths, phi, harm)
    return f / (jnp.pi * air_density * tip_radius**2)


def pressure_coefficients(normal_load, radius, widths, azimuth, air_density, rotor_speed, tip_radius,
                          states: StateSet = THESIS_STATES) -> Float[Array, " S"]:
    r"""The thesis' nondimensional pressure coefficients $\tau$ (Eqs. 2.82-2.84).

    $\tau = g / (\Omega R)^2$ with $g$ of :func:`load_forcing` (needs $\Omega > 0$).

    Args:
        normal_load: as :func:`load_forcing`, N/m, shape (B, n).
        radius: as :func:`load_forcing`, m, shape (n,).
        widths: as :func:`load_forcing`, m, shape (n,).
        azimuth: as :func:`load_forcing`, rad, shape (B,).
        air_density: kg/m^3.
        rotor_speed: $\Omega$, rad/s, > 0.
        tip_radius: $R$, m.
        states: the state set.

    Returns:
        $\tau$, dimensionless, shape (S,).
    """
    g = load_forcing(normal_load, radius, widths, azimuth, air_density, tip_radius, states)
    return g / (rotor_speed * tip_radius) ** 2


# --------------------------------------------------------------------------------------
# state equation, induced velocity, equilibrium


def state_derivative(
    states_vec: Float[Array, " S"],
    forcing: Float[Array, " S"],
    wind_normal,
    tip_radius,
    wind_inplane=0.0,
    states: StateSet = THESIS_STATES,
) -> Float[Array, " S"]:
    r"""Time derivative of the dimensional states (thesis Eqs. 2.64-2.65, module docstring).

    $$\frac{d\{a\}}{dt} = \frac{1}{R} [M]^{-1} \left(\frac{1}{2} \{g\} - [V] [L(X)]^{-1} \{a\}\right)$$

    with $\lambda_m$ (Eq. 2.81), $V$ (Eqs. 2.76-2.78) and $X$ (Eq. 2.72) from the current
    states ($X$ from the $\lambda_m$ of $L(0)$: one fixed-point pass).

    Args:
        states_vec: the states $a$, m/s, shape (S,).
        forcing: $g$ of :func:`load_forcing`, m^2/s^2, shape (S,).
        wind_normal: rotor-averaged wind normal to the rotor, m/s.
        tip_radius: $R$, m.
        wind_inplane: $\mu$, m/s.
        states: the state set.

    Returns:
        $d\{a\}/dt$, m/s^2, shape (S,).
    """
    # X depends on lambda_m, which depends on L(X): one fixed-point pass, X from the
    # lambda_m of L(0) (AeroDyn 14 uses the previous time step's lambda_m)
    lm0 = 2.0 / _SQRT3 * (jnp.asarray(_tables(states)[4][0]) @ states_vec)
    flow = flow_parameters(wind_normal, wind_inplane, lm0, states)
    y = jnp.linalg.solve(inflow_gain_matrix(flow.x, states), states_vec)  # L^-1 a
    flow = flow_parameters(wind_normal, wind_inplane, 2.0 / _SQRT3 * y[0], states)
    rhs = 0.5 * forcing - flow.diagonal * y
    return rhs / (apparent_mass(states) * tip_radius)


def induced_velocity(
    states_vec: Float[Array, " S"],
    radius: Float[Array, " n"],
    azimuth: Float[Array, " B"],
    tip_radius,
    states: StateSet = THESIS_STATES,
) -> Float[Array, "B n"]:
    r"""Axial induced velocity at the sections (thesis Eq. 2.63), positive upwind.

    $$w(r, \psi_q) = \sum \phi_n^m(r/R) \left[a_n^m \cos(m \psi_q) + b_n^m \sin(m \psi_q)\right]$$

    (the thesis' $\Omega R \sum \phi\, [\alpha \cos + \beta \sin]$ with dimensional states).

    Args:
        states_vec: the states, m/s, shape (S,).
        radius: section radii, m, shape (n,).
        azimuth: blade azimuths $\psi_q$, rad, shape (B,).
        tip_radius: $R$, m.
        states: the state set.

    Returns:
        $w$, m/s, shape (B, n).
    """
    phi = shape_functions(radius / tip_radius, states)  # (n, S)
    psi = jnp.asarray(azimuth, float)[:, None] * jnp.asarray(states.m, float)
    harm = jnp.where(jnp.asarray(states.is_sine), jnp.sin(psi), jnp.cos(psi))  # (B, S)
    return jnp.einsum("is,bs,s->bi", phi, harm, states_vec)


def to_thesis_states(states_vec, rotor_speed, tip_radius):
    r"""The thesis' nondimensional states $(\alpha, \beta)$, positive downwind.

    Args:
        states_vec: the dimensional states $a$, m/s, shape (S,).
        rotor_speed: $\Omega$, rad/s (nonzero).
        tip_radius: $R$, m.

    Returns:
        $-a / (\Omega R)$, shape (S,).
    """
    return -states_vec / (rotor_speed * tip_radius)


def from_thesis_states(alpha_beta, rotor_speed, tip_radius):
    r"""The dimensional states from the thesis' nondimensional ones (inverse of
    :func:`to_thesis_states`).

    Args:
        alpha_beta: the thesis' states $(\alpha, \beta)$, positive downwind, shape (S,).
        rotor_speed: $\Omega$, rad/s.
        tip_radius: $R$, m.

    Returns:
        $a = -\Omega R\, \alpha$, m/s, shape (S,).
    """
    return -alpha_beta * rotor_speed * tip_radius


def equilibrium_states(
    forcing: Float[Array, " S"],
    wind_normal,
    wind_inplane=0.0,
    states: StateSet = THESIS_STATES,
    n_newton: int = 8,
) -> Float[Array, " S"]:
    r"""Steady solution of the state equation, $[V][L]^{-1} \{a\} = \frac{1}{2} \{g\}$.

    Since $[V]$ is diagonal, $\{a\} = [L] [V]^{-1} \{g\} / 2$ once $V$ is known; $V$
    depends on the states only through
    $\lambda_m = \frac{2}{\sqrt 3} [V^{-1} g / 2]_{(0,1)} = g_1^0 / (\sqrt 3 V_T)$, i.e.
    the scalar momentum balance $\lambda_m V_T(\lambda_m) = g_1^0 / \sqrt 3 = c$
    ($T = 2 \rho \pi R^2 \lambda_m V_T$ for uniform load). Axial flow: closed form, the
    windmill root $\lambda_m = (U - \sqrt{U^2 - 4 c}) / 2$; beyond the momentum limit
    ($c > U^2 / 4$, $a > 1/2$, where GDW is not valid) the root $\lambda_m > U$ of
    $\lambda_m |U - \lambda_m| = c$ (finite, $\sqrt c$ at zero wind; the switch is
    discontinuous). With in-plane wind: ``n_newton`` Newton steps from the axial root.
    Differentiable (closed form / unrolled Newton).

    This neglects the apparent mass, which matters for harmonics that rotate with the
    blades ($m = B$); the periodic steady state of the full equation differs there.

    Args:
        forcing: $g$ of :func:`load_forcing`, m^2/s^2, shape (S,).
        wind_normal: rotor-averaged wind normal to the rotor $U$, m/s.
        wind_inplane: $\mu$, m/s.
        states: the state set.
        n_newton: Newton steps for skewed flow (static).

    Returns:
        The states $a$, m/s, shape (S,).
    """
    c = forcing[0] / _SQRT3
    u = jnp.asarray(wind_normal, float)
    mu = jnp.asarray(wind_inplane, float)
    disc = u**2 - 4.0 * c
    # windmill root; beyond the momentum limit (c > U^2/4) the root with lambda_m > U of
    # lambda_m |U - lambda_m| = c (V_T = |lambda|), e.g. lambda_m = sqrt(c) at U = 0
    lm = jnp.where(disc >= 0.0, 0.5 * (u - jnp.sqrt(jnp.maximum(disc, 0.0))),
                   0.5 * (u + jnp.sqrt(jnp.maximum(u**2 + 4.0 * c, 0.0))))

    def newton(_, lm):
        lam = u - lm
        vt = jnp.sqrt(mu**2 + lam**2)
        f = lm * vt - c
        df = vt - lm * lam / jnp.maximum(vt, 1e-12)
        return lm - f / jnp.where(jnp.abs(df) > 1e-12, df, 1e-12)

    lm = jax.lax.fori_loop(0, n_newton, newton, lm)
    flow = flow_parameters(u, mu, lm, states)
    lmat = inflow_gain_matrix(flow.x, states)
    return lmat @ (0.5 * forcing / flow.diagonal)


# --------------------------------------------------------------------------------------
# the Fig. 2.5 procedure


#: the choices of :attr:`GDWOptions.swirl`
GDW_SWIRLS = ("bem", "momentum", "none")


class GDWOptions(eqx.Module):
    r"""Static switches of the GDW element loads (:func:`gdw_section_loads`).

    Attributes:
        swirl: tangential induction $a'$: ``"bem"`` (from a steady BEMT solve of the same
            sections, as the thesis: GDW has no wake rotation), ``"momentum"`` (AeroDyn 14
            ``VINDINF``: $a'(1 + a') v_y^2 = w (v_x - w)$, no BEM solve: cheap) or
            ``"none"``.
        fallback: ``"aerodyn"``: use the BEMT loads (and drive the states toward the
            equilibrium of those loads) where the run's mean wind speed is below
            ``min_wind_speed`` (AeroDyn 14 switched GDW off for a wind file whose mean
            was below 8 m/s, once per run, "an empirical guess" of where it goes
            unstable; FAST 8 refused such a run: ``mean_wind_speed`` of
            :func:`gdw_section_loads`) or the rotor-averaged axial induction exceeds
            ``max_mean_induction`` (near $a = 1/2$ the mass-flow parameter $V \to 0$: the
            state equation is singular, turbulent-wake state). ``"none"``: always GDW.
            The induction tested is the BEMT's with ``swirl = "bem"`` (which solves the
            BEMT at every evaluation anyway), else the wake's own ($w / v_x$), and the
            BEMT is then solved only while the fallback is on (``lax.cond``; under
            ``vmap`` both branches run): with ``swirl = "momentum"`` an evaluation above
            ``min_wind_speed`` has no root find at all, the GDW's speed advantage
            (AeroDyn 14's set-up; ``benchmarks/bench_sweep.py --inflow gdw``).
        min_wind_speed: the fallback's wind speed threshold, m/s, >= 0.
        max_mean_induction: the fallback's mean axial induction threshold, in (0, 0.5].
        states: the :class:`StateSet`.

    Raises:
        InputError: ``swirl`` or ``fallback`` is not one of its choices, or a threshold
            is out of range.
    """

    swirl: str = eqx.field(static=True, default="bem")
    fallback: str = eqx.field(static=True, default="aerodyn")
    min_wind_speed: float = eqx.field(static=True, default=8.0)
    max_mean_induction: float = eqx.field(static=True, default=0.45)
    states: StateSet = eqx.field(static=True, default=THESIS_STATES)

    def __check_init__(self):
        check.one_of("GDWOptions.swirl", self.swirl, GDW_SWIRLS)
        check.one_of("GDWOptions.fallback", self.fallback, ("aerodyn", "none"))
        if not self.min_wind_speed >= 0.0:
            raise check.InputError(f"GDWOptions.min_wind_speed: must be >= 0, got {self.min_wind_speed!r}")
        if not 0.0 < self.max_mean_induction <= 0.5:
            raise check.InputError(
                f"GDWOptions.max_mean_induction: must be in (0, 0.5], got {self.max_mean_induction!r}")


class GDWLoads(eqx.Module):
    r"""Result of :func:`gdw_section_loads`.

    Attributes:
        sections: the element loads as a :class:`SectionSolution`, shape (B, n):
            ``axial_induction`` $= w / v_x$, ``loss_factor`` $= 1$ (GDW has no tip-loss
            factor) where GDW is used.
        derivative: $d\{a\}/dt$, m/s^2, shape (S,).
        induced_velocity: $w$, m/s, positive upwind, shape (B, n).
        forcing: $g$ of :func:`load_forcing`, m^2/s^2, shape (S,).
        fallback: whether the BEMT fallback was active (scalar bool).
    """

    sections: SectionSolution
    derivative: Float[Array, " S"]
    induced_velocity: Float[Array, "B n"]
    forcing: Float[Array, " S"]
    fallback: Bool[Array, ""]


def _blade_pitch(pitch, shape):
    pitch = jnp.asarray(pitch, float)
    return pitch[:, None] if pitch.ndim == 1 else jnp.broadcast_to(pitch, shape[:1])[:, None]


def _element_loads(turbine, vx, vy, pitch, w, swirl):
    """BE loads with the axial induced velocity ``w`` and the swirl velocity ``swirl`` (m/s)."""
    blade = turbine.aero_blade
    shape = vx.shape
    ux = vx - w
    uy = vy + swirl
    phi = jnp.arctan2(ux, uy)
    alpha = phi - blade.twist[None, :] - _blade_pitch(pitch, shape)
    sec_idx = jnp.broadcast_to(jnp.arange(shape[-1]), shape).reshape(-1)
    cl, cd, _ = blade.polars.coefficients(alpha.reshape(-1), sec_idx)
    cl, cd = cl.reshape(shape), cd.reshape(shape)
    speed = jnp.sqrt(ux**2 + uy**2)
    pn, pt = blade_element_loads(turbine.environment.air_density, blade.chord[None, :], speed, phi, cl, cd)
    return phi, alpha, cl, cd, speed, pn, pt


def _momentum_swirl(vx, vy, w):
    arg = 1.0 + 4.0 * w * (vx - w) / jnp.maximum(vy**2, 1e-12)
    return jnp.where(arg > 0.0, 0.5 * (-1.0 + jnp.sqrt(jnp.maximum(arg, 1e-300))), 0.0)


def gdw_section_loads(
    turbine: Turbine,
    states_vec: Float[Array, " S"],
    vx: Float[Array, "B n"],
    vy: Float[Array, "B n"],
    pitch,
    azimuth: Float[Array, " B"],
    rotor_speed=None,
    *,
    wind_normal=None,
    wind_inplane=0.0,
    mean_wind_speed=None,
    options: GDWOptions = GDWOptions(),
    bem_options: BEMOptions = BEMOptions(),
    bem_solver: AbstractInductionSolver = InflowAngleBracket(),
    section_mask=None,
) -> GDWLoads:
    r"""Element loads with the GDW induced velocity and the state derivative (Fig. 2.5).

    Per section: $w$ from :func:`induced_velocity`, $a'$ (``options.swirl``), the
    inflow angle $\phi = \operatorname{atan2}(v_x - w, v_y (1 + a'))$,
    $\alpha = \phi - \text{twist} - \text{pitch}$, $c_l$, $c_d$ from the polars,
    $W^2 = (v_x - w)^2 + (v_y (1 + a'))^2$ and the loads per unit span
    $p_n = q c\, (c_l \cos\phi + c_d \sin\phi)$, $p_t = q c\, (c_l \sin\phi - c_d \cos\phi)$
    ($q = \frac12 \rho W^2$); then the forcing (Eqs. 2.82-2.84) and $d\{a\}/dt$ (Eqs.
    2.64-2.65).

    Args:
        turbine: the turbine.
        states_vec: GDW states, m/s, shape (S,).
        vx: axial relative inflow at the sections without induction (as
            :func:`jaxrotor.aero.solve_sections`), m/s, shape (B, n).
        vy: in-plane relative inflow at the sections, m/s, shape (B, n).
        pitch: blade pitch, rad, scalar or shape (B,).
        azimuth: blade azimuths, rad, shape (B,) (module docstring).
        rotor_speed: unused by the dimensional state equation (kept for the thesis'
            signature; may be None).
        wind_normal: rotor-averaged wind normal to the rotor, m/s; default: the mean of
            ``vx`` over all sections.
        wind_inplane: $\mu$, m/s (skewed flow).
        mean_wind_speed: the run's mean hub-height wind speed, m/s (the wind field's
            ``mean_hub_speed()``), which the fallback's wind test compares with
            ``options.min_wind_speed``: a run-level decision, as AeroDyn 14's (tested on
            the wind file's mean when it started), so that a turbulent run near the
            threshold does not switch between the two models' loads with every gust.
            None: ``wind_normal`` at this instant (a steady or uncoupled evaluation).
        section_mask: 1 where a section exists, 0 where it does not (beyond a broken
            blade's tip), shape (B, n), or None: the missing sections' loads are zero and
            do not force the wake.
        options: :class:`GDWOptions`.
        bem_options: the corrections of the BEMT solves it needs (the swirl ``"bem"`` and
            the fallback).
        bem_solver: their induction solver.

    Returns:
        The :class:`GDWLoads`.
    """
    del rotor_speed
    opt = options
    rotor = turbine.rotor
    rr = rotor.tip_radius
    radius = section_radius(turbine)
    widths = element_widths(turbine, radius)
    vx = jnp.asarray(vx, float)
    vy = jnp.asarray(vy, float)
    shape = jnp.broadcast_shapes(vx.shape, vy.shape)
    vx, vy = jnp.broadcast_to(vx, shape), jnp.broadcast_to(vy, shape)
    u_n = jnp.mean(vx) if wind_normal is None else jnp.asarray(wind_normal, float)

    w = induced_velocity(states_vec, radius, azimuth, rr, opt.states)

    def bem_solve():
        return solve_sections(turbine, vx, vy, pitch, options=bem_options, solver=bem_solver)

    bem = bem_solve() if opt.swirl == "bem" else None  # (else only where the fallback is on: below)
    if opt.swirl == "bem":
        swirl = bem.tangential_induced_velocity
    elif opt.swirl == "momentum":
        swirl = vy * _momentum_swirl(vx, vy, w)
    else:
        swirl = jnp.zeros(shape)
    phi, alpha, cl, cd, speed, pn, pt = _element_loads(turbine, vx, vy, pitch, w, swirl)
    sections = SectionSolution(
        radius=jnp.broadcast_to(radius, shape), inflow_angle=phi, angle_of_attack=alpha,
        axial_induction=jnp.where(vx != 0, w / jnp.where(vx != 0, vx, 1.0), 0.0),
        tangential_induction=jnp.where(vy != 0, swirl / jnp.where(vy != 0, vy, 1.0), 0.0),
        axial_induced_velocity=w, tangential_induced_velocity=swirl, cl=cl, cd=cd,
        loss_factor=jnp.ones(shape), relative_speed=speed, normal_load=pn, tangential_load=pt,
        status=jnp.full(shape, SectionStatus.successful, int),
    )
    use_bem = jnp.asarray(False)
    low_wind = (u_n if mean_wind_speed is None else jnp.asarray(mean_wind_speed, float)) < opt.min_wind_speed
    if opt.fallback == "aerodyn" and bem is not None:  # the BEMT solved anyway (its swirl): its induction decides
        use_bem = low_wind | (jnp.mean(bem.axial_induction) > opt.max_mean_induction)
        sections = jax.tree_util.tree_map(lambda b, g: jnp.where(use_bem, b, g), bem, sections)
    elif opt.fallback == "aerodyn":  # the wake's own induction decides; the BEMT is solved only where it is on
        use_bem = low_wind | (jnp.mean(sections.axial_induction) > opt.max_mean_induction)
        gdw_sections = sections
        sections = jax.lax.cond(use_bem, bem_solve, lambda: gdw_sections)
    if section_mask is not None:
        sections = eqx.tree_at(lambda sc: (sc.normal_load, sc.tangential_load), sections,
                               (sections.normal_load * section_mask, sections.tangential_load * section_mask))
    forcing = load_forcing(sections.normal_load, radius, widths, azimuth,
                           turbine.environment.air_density, rr, opt.states)
    deriv = state_derivative(states_vec, forcing, u_n, rr, wind_inplane, opt.states)
    return GDWLoads(sections=sections, derivative=deriv, induced_velocity=w, forcing=forcing, fallback=use_bem)


def initial_states(
    turbine: Turbine,
    vx: Float[Array, "B n"],
    vy: Float[Array, "B n"],
    pitch,
    azimuth: Float[Array, " B"],
    *,
    rotor_speed=None,
    wind_normal=None,
    wind_inplane=0.0,
    options: GDWOptions = GDWOptions(),
    bem_options: BEMOptions = BEMOptions(),
) -> Float[Array, " S"]:
    r"""Fig. 2.5's start: the states in equilibrium with the steady BEMT loads at these
    sections (the thesis runs BEMT first and hands its loads to GDW).

    :func:`equilibrium_states` (no apparent mass), except, when ``rotor_speed`` is given,
    for the harmonics $m = k B$ ($B$ blades, $k \ge 1$): $B$ equal blades force them at
    the frequency $\omega = m \Omega$ ($g^c + i g^s = G e^{i \omega t}$), where the
    apparent mass matters (for WindPACT at 12 m/s the quasi-steady (3,4) state is 2.8
    times the periodic one). Those get the periodic solution of their (cosine, sine) pair,

    $$\left(i \omega R M + [V][L]^{-1}\right) Z = \frac{g^c + i g^s}{2}, \qquad
    a = \operatorname{Re} Z, \quad b = \operatorname{Im} Z$$

    (with the blocks of $L$ at the current $X$, and the cosine/sine blocks taken equal,
    exact for axial flow where $L^c = L^s$ on $m > 0$).

    Args:
        turbine: the turbine.
        vx: axial relative inflow at the sections without induction, m/s, shape (B, n).
        vy: in-plane relative inflow at the sections, m/s, shape (B, n).
        pitch: blade pitch, rad, scalar or shape (B,).
        azimuth: blade azimuths, rad, shape (B,).
        rotor_speed: $\Omega$, rad/s, or None for the equilibrium of every harmonic.
        wind_normal: rotor-averaged wind normal to the rotor, m/s; default: the mean of
            ``vx``.
        wind_inplane: $\mu$, m/s.
        options: :class:`GDWOptions` (its state set).
        bem_options: the corrections of the BEMT solve.

    Returns:
        The states, m/s, shape (S,).
    """
    sec = solve_sections(turbine, vx, vy, pitch, options=bem_options)
    radius = section_radius(turbine)
    st = options.states
    g = load_forcing(sec.normal_load, radius, element_widths(turbine, radius), azimuth,
                     turbine.environment.air_density, turbine.rotor.tip_radius, st)
    u_n = jnp.mean(jnp.asarray(vx, float)) if wind_normal is None else wind_normal
    a = equilibrium_states(g, u_n, wind_inplane, st)
    nb = turbine.rotor.n_blades
    ic = [i for i, (m, _) in enumerate(st.cos_mn) if m > 0 and m % nb == 0]
    if rotor_speed is None or not ic:
        return a
    isn = [st.n_cos + st.sin_mn.index(st.cos_mn[i]) for i in ic]  # the sine partners
    rr = turbine.rotor.tip_radius
    lm = mean_induced_velocity(a, inflow_gain_matrix(0.0, st))
    flow = flow_parameters(u_n, wind_inplane, lm, st)
    lmat = inflow_gain_matrix(flow.x, st)
    ic_a, is_a = jnp.asarray(ic), jnp.asarray(isn)
    blk = lmat[ic_a[:, None], ic_a[None, :]]
    amat = flow.diagonal[ic_a][:, None] * jnp.linalg.inv(blk)
    omega = jnp.asarray([st.cos_mn[i][0] for i in ic], float) * jnp.asarray(rotor_speed, float)
    k = apparent_mass(st)[ic_a]
    lhs = 1j * jnp.diag(omega * rr * k) + amat
    z = jnp.linalg.solve(lhs, 0.5 * (g[ic_a] + 1j * g[is_a]))
    return a.at[ic_a].set(jnp.real(z)).at[is_a].set(jnp.imag(z))
