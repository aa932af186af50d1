"""The rotor model of a turbine: element properties, the faults applied, the FEM operators
of every blade and the Rayleigh damping fitted to the blade's first flap and edge modes
(:func:`build_rotor_model`); the first natural frequencies of a turbine's blade
(:func:`blade_modes_summary`).

??? cite "References"

    - D. Ju, "Modeling of a Wind Turbine Rotor-Blade System and its Applications", PhD
      thesis, University of Calgary, 2017, doi:10.11575/PRISM/26945.
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from .. import _validate as check
from . import elements as el
from ._faults import PointMass, apply_faults, point_masses
from ._modal import blade_modes, rotor_blade_modes
from ._operators import (RotorModel, StructureOptions, fem_operators, point_mass_operators, rayleigh_coefficients,
                         with_rayleigh_damping)


def build_rotor_model(turbine, n_elements: int = 15, options: StructureOptions = StructureOptions(),
                      faults=(), sampling: str = "mean", damping="elastodyn",
                      hub_inertia=None, crack_smoothing: float = 0.0) -> RotorModel:
    r"""The full FEM rotor model of a :class:`jaxrotor.Turbine` (thesis Eq. 3.35).

    Args:
        turbine: the turbine (``structural_blade``, ``rotor``, ``environment`` are used).
        n_elements: elements per blade (static; thesis 15).
        options: the switches (:class:`StructureOptions`).
        faults: a sequence of fault objects (:class:`jaxrotor.structure.IceAccretion`,
            :class:`~jaxrotor.structure.StiffnessLoss`,
            :class:`~jaxrotor.structure.BilinearCrack`,
            :class:`~jaxrotor.structure.PointMass`).
        sampling: element property sampling, one of ``"mean"``, ``"midpoint"``,
            ``"linear"``; see :mod:`jaxrotor.structure.elements`.
        damping: ``"elastodyn"``: Rayleigh $\alpha$, $\beta$ matching the blade's first
            flap and first edge damping ratios (``flap_damping[0]``, ``edge_damping[0]``)
            at the blade's own non-rotating first flap and edge frequencies; or
            ``(alpha, beta)`` (1/s, s); or ``None``.
        hub_inertia: kg m^2; default ``rotor.hub_inertia``.
        crack_smoothing: see :class:`RotorModel`.

    Returns:
        The :class:`RotorModel`.

    Raises:
        InputError: the turbine has no structural blade, ``n_elements`` is not an integer
            >= 1, ``sampling`` or ``damping`` is not one of the choices, or a fault names a
            blade or element that does not exist, or a point mass off the blade.
    """
    sb = turbine.structural_blade
    if sb is None:
        raise check.InputError(f"Turbine({turbine.name!r}).structural_blade: required, got None")
    if not isinstance(n_elements, (int, np.integer)) or n_elements < 1:
        raise check.InputError(f"build_rotor_model.n_elements: must be an integer >= 1, got {n_elements!r}")
    check.one_of("build_rotor_model.sampling", sampling, el.SAMPLINGS)
    if not (damping is None or (isinstance(damping, str) and damping == "elastodyn")
            or (isinstance(damping, (tuple, list)) and len(damping) == 2)):
        raise check.InputError(f"build_rotor_model.damping: 'elastodyn', None or (alpha, beta), got {damping!r}")
    if isinstance(damping, list):
        damping = tuple(damping)
    for f in faults:
        if isinstance(f, PointMass):
            f.check_radius(turbine.rotor.hub_radius, turbine.rotor.tip_radius)
    return _build_jit(sb, turbine.rotor, turbine.environment.gravity, int(n_elements), options,
                      tuple(faults), sampling, damping, hub_inertia, float(crack_smoothing))


def _build(sb, rotor, gravity, n_elements, options, faults, sampling, damping, hub_inertia,
           crack_smoothing):
    nb = rotor.n_blades
    base = el.element_properties(sb, rotor.hub_radius, rotor.tip_radius, n_elements, sampling)
    props, cracks = apply_faults(base, nb, faults)
    if cracks:  # one vmapped build; uncracked blades get a zero-size crack
        none = (0, 0.0, 1)
        e_idx = jnp.array([int(cracks.get(j, none)[0]) for j in range(nb)])
        frac = jnp.stack([jnp.asarray(cracks.get(j, none)[1], float) for j in range(nb)])
        side = jnp.array([float(cracks.get(j, none)[2]) for j in range(nb)])
        blades = jax.vmap(lambda p, e, f, s: fem_operators(p, options, (e, f, s)))(props, e_idx, frac, side)
    else:
        blades = jax.vmap(lambda p: fem_operators(p, options))(props)
    masses = point_masses(faults, nb, rotor.hub_radius)
    if masses is not None:  # before the damping: C = alpha M + beta K uses the new M

        def add(ops, p, ms, rs):
            for i in range(ms.shape[0]):
                ops = point_mass_operators(ops, p, ms[i], rs[i], options)
            return ops

        blades = jax.vmap(add)(blades, props, *masses)
    if damping == "elastodyn":
        intact = fem_operators(base, options)
        res = blade_modes(intact, options, 0.0, 0.0, gravity=False)
        f1, e1 = res.first_flap_edge(1)
        w_f, w_e = 2 * jnp.pi * f1[0], 2 * jnp.pi * e1[0]
        alpha, beta = rayleigh_coefficients(w_f, sb.flap_damping[0], w_e, sb.edge_damping[0])
    elif damping is None:
        alpha, beta = 0.0, 0.0
    else:
        alpha, beta = damping
    if not options.damping:
        alpha, beta = 0.0, 0.0
    blades = jax.vmap(lambda o: with_rayleigh_damping(o, alpha, beta))(blades)
    hub = rotor.hub_inertia if hub_inertia is None else jnp.asarray(hub_inertia, float)
    return RotorModel(blades=blades, elements=props, hub_inertia=hub, gravity=gravity,
                      options=options, n_blades=nb, crack_smoothing=crack_smoothing)


_build_jit = eqx.filter_jit(_build)


@eqx.filter_jit
def _summary_modes(model, rotor_speed, pitch, n_modes):
    return rotor_blade_modes(model, rotor_speed, pitch).first_flap_edge(n_modes)


def blade_modes_summary(turbine, rpm, pitch=0.0, n_modes: int = 3, n_elements: int = 15,
                        options: StructureOptions = StructureOptions(), sampling: str = "mean") -> dict:
    """First flap and edge natural frequencies of the turbine's blade, gravity off, for the
    CLI.

    Args:
        turbine: the turbine.
        rpm: rotor speed, rpm.
        pitch: rad.
        n_modes: flap and edge modes each.
        n_elements: elements per blade.
        options: the switches.
        sampling: element property sampling (:func:`build_rotor_model`).

    Returns:
        ``{"rpm", "pitch_deg", "n_elements", "flap_hz", "edge_hz"}`` (plain Python floats
        and lists of floats, Hz).
    """
    model = build_rotor_model(turbine, n_elements, options, sampling=sampling, damping=None)
    f, e = _summary_modes(model, jnp.asarray(float(rpm) * np.pi / 30.0), jnp.asarray(pitch, float), n_modes)
    return {
        "rpm": float(rpm),
        "pitch_deg": round(float(np.degrees(pitch)), 10),
        "n_elements": int(n_elements),
        "flap_hz": [float(x) for x in np.asarray(f)],
        "edge_hz": [float(x) for x in np.asarray(e)],
    }
