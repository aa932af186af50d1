r"""Reduced structural models: modal (Ritz) reduction of the FEM and the thesis' two-mode
assumed-mode model (Eqs. 3.36-3.37).

Ritz reduction: $q_{fem} = \Phi p$ with $\Phi$ (4 m, n) the first modes of each blade at a
reference rotor speed and pitch. Every operator of
:class:`jaxrotor.structure.BladeOperators` is projected separately ($\Phi^T M \Phi$,
$\Phi^T K \Phi$, $\Phi^T K_c \Phi$, $\Phi^T K_m \Phi$, the flap/edge mass parts, coupling
and weight vectors), so $K(\Omega, \theta) = K_0 + \Omega^2 (K_c - M_{yy}(\theta))$ stays
exact in the reduced space and the reduced model runs through the same
:func:`jaxrotor.structure.rotor_dynamics`. With the highest element modes (kHz) gone an
explicit solver can take large steps.

??? cite "References"

    - D. Ju, "Modeling of a Wind Turbine Rotor-Blade System and its Applications", PhD
      thesis, University of Calgary, 2017, doi:10.11575/PRISM/26945.
    - J. M. Jonkman, "Modeling of the UAE Wind Turbine for Refinement of FAST_AD",
      NREL/TP-500-34755, 2003 (ch. 4: ElastoDyn's twisted mode shapes).
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from .. import _validate as check
from ._loads import project_distributed_loads, tip_deflection
from ._modal import blade_modes, with_gravity
from ._operators import RotorModel, effective_stiffness


def _reduce(model: RotorModel, bases):
    ops = jax.vmap(lambda o, phi: o.project(phi))(model.blades, bases)
    return eqx.tree_at(lambda m: m.blades, model, ops)


def modal_basis(model: RotorModel, blade: int = 0, n_flap: int = 4, n_edge: int = 4,
                rotor_speed=0.0, pitch=0.0):
    """Mass-normalised mode shapes of one blade: its first flap and edge modes.

    Args:
        model: the :class:`RotorModel`.
        blade: the blade, 0-based.
        n_flap: flap modes (static).
        n_edge: edge modes (static).
        rotor_speed: rad/s.
        pitch: rad.

    Returns:
        The modes as columns, ascending frequency, shape (k, n_flap + n_edge).
    """
    res = blade_modes(model.blade(blade), model.options, rotor_speed, pitch)
    idx = res.mode_indices(n_flap, n_edge)
    return res.shapes[:, idx]


def modal_reduction(model: RotorModel, n_flap: int = 4, n_edge: int = 4, cutoff_hz=None,
                    rotor_speed=0.0, pitch=0.0) -> RotorModel:
    """A Ritz-reduced :class:`RotorModel` (module docstring).

    Keeps each blade's first ``n_flap`` flap and ``n_edge`` edge modes (computed for each
    blade, so faults are kept), or, with ``cutoff_hz``, all modes below that frequency
    (needs concrete values; not under jit). The basis is computed at ``rotor_speed`` and
    ``pitch``; the full rotor-speed and pitch dependence is kept in the projected
    operators.

    Args:
        model: the full FEM :class:`RotorModel`.
        n_flap: flap modes per blade.
        n_edge: edge modes per blade.
        cutoff_hz: keep every mode below it, Hz (None: use ``n_flap``, ``n_edge``).
        rotor_speed: rad/s.
        pitch: rad.

    Returns:
        The reduced :class:`RotorModel`.

    Raises:
        InputError: no mode lies below ``cutoff_hz``.
    """
    if cutoff_hz is not None:
        res = _all_blade_modes(model, jnp.asarray(rotor_speed, float), jnp.asarray(pitch, float))
        n = int(np.max(np.sum(np.asarray(res.frequencies_hz) < cutoff_hz, axis=-1)))
        if n < 1:
            raise check.InputError(f"modal_reduction.cutoff_hz: no mode below {cutoff_hz!r} Hz")
        return _reduce(model, res.shapes[:, :, :n])
    return _modal_reduction_jit(model, int(n_flap), int(n_edge), rotor_speed, pitch)


@eqx.filter_jit
def _all_blade_modes(model, rotor_speed, pitch):
    return jax.vmap(lambda o: blade_modes(o, model.options, rotor_speed, pitch))(model.blades)


@eqx.filter_jit
def _modal_reduction_jit(model, n_flap, n_edge, rotor_speed, pitch):
    def basis(ops):
        res = blade_modes(ops, model.options, rotor_speed, pitch)
        return res.shapes[:, res.mode_indices(n_flap, n_edge)]

    return _reduce(model, jax.vmap(basis)(model.blades))


def static_deflection(model: RotorModel, forces, rotor_speed=0.0, pitch=0.0, blade: int = 0):
    r"""Static blade coordinates $K(\Omega, \theta)^{-1} F$ of one blade (gravity off).

    Args:
        model: the :class:`RotorModel`.
        forces: generalized forces $F$, shape (k,).
        rotor_speed: $\Omega$, rad/s.
        pitch: $\theta$, rad.
        blade: the blade, 0-based.

    Returns:
        The coordinates, shape (k,).
    """
    ops = model.blade(blade)
    opt = model.options
    k = effective_stiffness(ops, with_gravity(opt, False), rotor_speed, pitch, 0.0, 0.0)
    return jnp.linalg.solve(k, forces)


def compare_reduction(model: RotorModel, n_modes_list=(1, 2, 4, 6, 8), rotor_speed=0.0, pitch=0.0,
                      uniform_load=1000.0, n_compare: int = 3):
    """Reduced vs full FEM as the number of kept modes per direction grows.

    For each ``n`` in ``n_modes_list`` (n flap + n edge modes): the first ``n_compare`` flap and
    edge frequencies at ``rotor_speed`` and the static out-of-plane tip deflection under a
    uniform out-of-plane load, gravity off.

    Args:
        model: the full FEM :class:`RotorModel`.
        n_modes_list: the numbers of modes per direction to try.
        rotor_speed: rad/s.
        pitch: rad.
        uniform_load: the out-of-plane load, N/m.
        n_compare: frequencies compared per direction.

    Returns:
        A dict: ``full`` (``flap_hz``, ``edge_hz``, ``tip``) and ``reduced``: a list of dicts
        with ``n``, ``flap_hz``, ``edge_hz``, ``tip``, ``flap_err``, ``edge_err`` (relative,
        NaN where the reduced model has fewer modes) and ``tip_err`` (relative); Hz and m.
    """
    def summary(mdl):
        f, e, isf, tip = _summary(mdl, rotor_speed, pitch, float(uniform_load), n_compare)
        nf = int(np.sum(np.asarray(isf)))
        ne = isf.shape[0] - nf
        tip = float(tip)
        pad = lambda a: np.pad(np.asarray(a), (0, n_compare - len(a)), constant_values=np.nan)
        f = np.where(np.arange(n_compare) < nf, pad(f), np.nan)
        e = np.where(np.arange(n_compare) < ne, pad(e), np.nan)
        return f, e, tip

    ff, fe, ft = summary(model)
    rows = []
    for n in n_modes_list:
        red = modal_reduction(model, n, n, rotor_speed=0.0, pitch=pitch)
        f, e, t = summary(red)
        rows.append(dict(n=int(n), flap_hz=f, edge_hz=e, tip=t, flap_err=f / ff - 1,
                         edge_err=e / fe - 1, tip_err=t / ft - 1))
    return dict(full=dict(flap_hz=ff, edge_hz=fe, tip=ft), reduced=rows)


@eqx.filter_jit
def _summary(mdl, rotor_speed, pitch, uniform_load, n_compare):
    res = blade_modes(mdl.blade(0), mdl.options, rotor_speed, pitch)
    f, e = res.first_flap_edge(n_compare)
    r0 = mdl.elements.hub_radius[0]
    radii = jnp.stack([r0, r0 + mdl.elements.length[0]])
    p = jnp.full((2,), uniform_load)
    forces, _ = project_distributed_loads(mdl, radii, p, 0.0 * p, pitch)
    q0 = static_deflection(mdl, forces[0], rotor_speed, pitch)
    q = jnp.zeros((mdl.n_blades, q0.shape[0])).at[0].set(q0)
    return f, e, res.is_flap, tip_deflection(mdl, q, pitch)[0][0]


def _poly_mode(coeffs, x, length):
    """ElastoDyn mode shape ``sum_k c_k (x/L)^k`` (k = 2..6) and its slope at x, m."""
    s = x / length
    pw = jnp.arange(2, 7)
    w = jnp.sum(coeffs[None, :] * s[:, None] ** pw[None, :], -1)
    dw = jnp.sum(coeffs[None, :] * pw[None, :] * s[:, None] ** (pw[None, :] - 1), -1) / length
    return w, dw


#: the damping of an assumed-mode model: the FEM's Rayleigh matrix projected on the modes
#: (the thesis), or ElastoDyn's rule per mode (:func:`elastodyn_damping`)
ASSUMED_MODE_DAMPING = ("projected", "elastodyn")


def assumed_mode_model(model: RotorModel, blade_data, modes=("flap1", "edge1"), twisted: bool = False,
                       damping: str = "projected") -> RotorModel:
    r"""The thesis' assumed-mode model (Eqs. 3.36-3.37): $u(x, t) = \sum_i \phi_i(x)\, q_i(t)$
    with the ElastoDyn polynomial mode shapes of ``blade_data`` (:class:`jaxrotor.StructuralBlade`,
    ``flap_mode_1``, ``flap_mode_2``, ``edge_mode_1``; unit tip deflection).

    The mode shapes are Hermite-interpolated onto the FEM nodes (displacement and slope) and
    the FEM operators projected on them (a Ritz model with the assumed shapes; the energy
    integrals are the FEM's, so the element properties and all coupling, gravity and
    centrifugal terms are the same as the FEM's). Default: one flap and one edge mode per
    blade (two modes), the model the thesis linearises for its observer (ch. 5).

    ``twisted=False`` (the thesis): each polynomial is the deflection along the flap (or
    edge) direction of the pitched, untwisted blade. ``twisted=True`` (ElastoDyn's
    ``TwistedSF``, Jonkman 2003 ch. 4): the polynomial's *curvature* $\phi''(x)$ lies along
    the local principal axis, turned by the structural twist $\theta_t(x)$, and the
    deflections are its double integral from the clamped root:

    $$\text{flap: } (u_f'', u_e'') = \phi''(x)\, (\cos\theta_t, \sin\theta_t), \qquad
    \text{edge: } (u_f'', u_e'') = \phi''(x)\, (-\sin\theta_t, \cos\theta_t),$$

    so a flap mode of a twisted blade also moves in plane. With ``modes=("flap1", "flap2",
    "edge1")`` this is the blade model of OpenFAST's ElastoDyn.

    Args:
        model: the full FEM :class:`RotorModel` (its operators are projected).
        blade_data: the :class:`jaxrotor.StructuralBlade` with the mode-shape polynomials.
        modes: the modes kept, from ``"flap1"``, ``"flap2"``, ``"edge1"``.
        twisted: use ElastoDyn's twisted shape functions.
        damping: ``"projected"``: the FEM's Rayleigh damping projected on the modes (a
            Rayleigh pair matched at two frequencies damps every other mode differently:
            ElastoDyn's second flap mode 11.5 % for the deck's 3.882 %); ``"elastodyn"``:
            ElastoDyn's rule, each mode its own ratio (:func:`elastodyn_damping`).

    Returns:
        The assumed-mode :class:`RotorModel`, one coordinate per mode and blade.

    Raises:
        InputError: an unknown mode name or damping rule.

    ??? cite "References"

        - D. Ju, "Modeling of a Wind Turbine Rotor-Blade System and its Applications",
          PhD thesis, University of Calgary, 2017, doi:10.11575/PRISM/26945.
        - J. M. Jonkman, "Modeling of the UAE Wind Turbine for Refinement of FAST_AD",
          NREL/TP-500-34755, 2003.
    """
    modes = tuple(modes)
    for m in modes:
        check.one_of("assumed_mode_model.modes", m, ("flap1", "flap2", "edge1"))
    check.one_of("assumed_mode_model.damping", damping, ASSUMED_MODE_DAMPING)
    reduced = _assumed_mode_jit(model, blade_data, modes, bool(twisted))
    if damping == "elastodyn" and model.options.damping:
        reduced = elastodyn_damping(reduced, modes, blade_data)
    return reduced


def elastodyn_damping(model: RotorModel, modes, blade_data) -> RotorModel:
    r"""ElastoDyn's structural damping of an assumed-mode model: each mode $L$ damped by its
    own ratio $\zeta_L$ at its non-rotating frequency $f_L$, by a column of the stiffness
    of its family (flap or edge; no flap-edge damping):

    $$C_{IL} = \frac{\zeta_L\, K_{IL}}{\pi f_L}, \qquad f_L = \frac{1}{2\pi}
    \sqrt{K_{LL} / M_{LL}}, \qquad I, L \text{ both flap or both edge}$$

    (ElastoDyn.f90 ``Coeff``: ``CBF(K,I,L) = 0.01 BldFlDmp(L) KBF(K,I,L) / (pi FreqBF(K,L,1))``,
    ``CBE`` likewise; $K$, $M$ here the projected elastic stiffness and mass, whose flap
    frequencies are ElastoDyn's within 0.2 % for the first flap and edge modes of the bundled
    WindPACT deck, 2 % for the second flap mode). For a single
    mode this is $2 \zeta \omega M$, what the Rayleigh pair of
    :func:`jaxrotor.structure.build_rotor_model` gives at the first flap and edge
    frequencies; the two differ at every other mode (the second flap mode: 11.5 % against
    the deck's 3.882 %).

    Args:
        model: an assumed-mode :class:`RotorModel` with the coordinates ``modes``.
        modes: its mode names, from ``"flap1"``, ``"flap2"``, ``"edge1"``.
        blade_data: the :class:`jaxrotor.StructuralBlade` (``flap_damping``,
            ``edge_damping``: fractions of critical).

    Returns:
        The model with each blade's ``damping`` replaced.
    """
    zeta = jnp.stack([blade_data.flap_damping[0] if m == "flap1" else blade_data.flap_damping[1] if m == "flap2"
                      else blade_data.edge_damping[0] for m in modes])
    family = np.array([m.startswith("edge") for m in modes])
    same = jnp.asarray(family[:, None] == family[None, :])

    def one(ops):
        k, m = ops.stiffness, ops.mass
        freq = jnp.sqrt(jnp.diag(k) / jnp.diag(m)) / (2 * jnp.pi)
        c = jnp.where(same, k * (zeta / (jnp.pi * freq))[None, :], 0.0)
        return eqx.tree_at(lambda o: o.damping, ops, c)

    return eqx.tree_at(lambda mm: mm.blades, model, jax.vmap(one)(model.blades))


def _twisted_mode(coeffs, x, length, span_fraction, twist, edge: bool, n_fine: int = 4001):
    """Nodal flap and edge (displacement, slope) at ``x`` of an ElastoDyn twisted shape."""
    xf = jnp.linspace(0.0, length, n_fine)
    s = xf / length
    pw = jnp.arange(2, 7)
    curv = jnp.sum(coeffs[None, :] * (pw * (pw - 1))[None, :] * s[:, None] ** (pw[None, :] - 2), -1) / length**2
    th = jnp.interp(s, span_fraction, twist)
    c, sn = jnp.cos(th), jnp.sin(th)
    kf, ke = (-sn * curv, c * curv) if edge else (c * curv, sn * curv)

    def integrate(y):
        return jnp.concatenate([jnp.zeros((1,)), jnp.cumsum(0.5 * (y[1:] + y[:-1]) * jnp.diff(xf))])

    out = []
    for k in (kf, ke):
        slope = integrate(k)
        disp = integrate(slope)
        out.append(jnp.stack([jnp.interp(x, xf, disp), jnp.interp(x, xf, slope)], -1).reshape(-1))
    return out


@eqx.filter_jit
def _assumed_mode_jit(model, blade_data, modes, twisted):
    coeff = {"flap1": blade_data.flap_mode_1, "flap2": blade_data.flap_mode_2, "edge1": blade_data.edge_mode_1}
    p = model.elements
    length = p.length[0]
    x = jnp.linspace(0.0, 1.0, p.n_elements + 1)[1:] * length
    n = 2 * x.shape[0]
    cols = []
    for m in modes:
        if twisted:
            nodal_f, nodal_e = _twisted_mode(coeff[m], x, length, blade_data.span_fraction,
                                             blade_data.structural_twist, edge=m.startswith("edge"))
            cols.append(jnp.concatenate([nodal_f, nodal_e]))
            continue
        w, dw = _poly_mode(coeff[m], x, length)
        nodal = jnp.stack([w, dw], -1).reshape(-1)
        z = jnp.zeros((n,))
        cols.append(jnp.concatenate([nodal, z]) if m.startswith("flap") else jnp.concatenate([z, nodal]))
    phi = jnp.stack(cols, -1)
    bases = jnp.broadcast_to(phi, (model.n_blades,) + phi.shape)
    return _reduce(model, bases)
