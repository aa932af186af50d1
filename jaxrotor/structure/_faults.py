r"""Blade faults as parameter changes on chosen elements of a chosen blade (thesis 4.5.2, 4.6.2).

Blade and element indices are 0-based: the thesis' "element 6 of blade 3" is
``blade=2, elements=(5,)``. Magnitudes are array leaves, so results are differentiable in
them (e.g. for gradient-based fault identification); indices are static.

* :class:`IceAccretion`: $\rho \to \rho \cdot$ ``mass_factor`` $+$ ``added_mass_density``
  (thesis: density doubled, ``mass_factor=2``).
* :class:`StiffnessLoss`: $EI \to EI\, (1 - \text{fraction})$ in flap and/or edge.
* :class:`BilinearCrack`: a breathing crack; the element's principal flap stiffness drops by
  ``fraction`` while the element is in tension on the cracked side (mean curvature of the
  element $\text{side} \cdot \kappa > 0$; ``side=+1``: crack on the upwind surface, which is
  in tension when the blade bends downwind). Implemented as a state-dependent stiffness
  $K + H(\kappa(q))\, \Delta K$ (force-based, the usual bilinear-oscillator model; the
  restoring force is continuous in $q$ only at $\kappa = 0$ for the element's own
  curvature, so the energy is not exactly conserved through switches).
  ``RotorModel.crack_smoothing > 0`` replaces the step $H$ with a logistic function for
  smooth gradients. One crack per blade.
* :class:`PointMass`: a concentrated mass $m$ at a radius $r_m$ (a mass imbalance: a lost
  balance weight, a water or debris pocket): the exact point-mass terms of every energy
  integral (:func:`jaxrotor.structure.point_mass_operators`), differentiable in $m$ and
  in the (continuous) radius. ``blade=None`` puts one on every blade, with ``mass`` and
  ``radius`` of shape (B,) (zero mass: intact), for fitting all blades at once.

A pitch misalignment of one blade (an aerodynamic imbalance) is not a structural change:
it is :class:`jaxrotor.control.PitchOffset` / ``PitchSchedule.blade_offset``.

??? cite "References"

    - D. Ju, "Modeling of a Wind Turbine Rotor-Blade System and its Applications", PhD
      thesis, University of Calgary, 2017, doi:10.11575/PRISM/26945.
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
from jaxtyping import Array, Float

from .. import _validate as check
from .elements import ElementProperties


def _idx(owner, elements, m):
    els = tuple(int(e) for e in (elements if isinstance(elements, (tuple, list)) else (elements,)))
    for e in els:
        if not 0 <= e < m:
            raise check.InputError(f"{owner}.elements: element index {e} outside 0..{m - 1}")
    return els


class IceAccretion(eqx.Module):
    r"""Added mass on some elements of one blade: $\rho \to \rho \cdot$ ``mass_factor`` $+$
    ``added_mass_density``.

    Attributes:
        blade: the blade, 0-based (static).
        elements: the elements, 0-based, a tuple (static; an int is taken as one element).
        mass_factor: factor on the mass density, >= 0 (thesis: 2).
        added_mass_density: added mass per unit length, kg/m, >= 0.
    """

    blade: int = eqx.field(static=True)
    elements: tuple = eqx.field(static=True)
    mass_factor: Float[Array, ""] = 2.0
    added_mass_density: Float[Array, ""] = 0.0

    def __init__(self, blade, elements, mass_factor=2.0, added_mass_density=0.0):
        self.blade = int(blade)
        self.elements = tuple(int(e) for e in (elements if isinstance(elements, (tuple, list)) else (elements,)))
        self.mass_factor = jnp.asarray(mass_factor, float)
        self.added_mass_density = jnp.asarray(added_mass_density, float)

    def __check_init__(self):
        check.nonnegative("IceAccretion", "mass_factor", self.mass_factor)
        check.nonnegative("IceAccretion", "added_mass_density", self.added_mass_density)

    def apply(self, p: ElementProperties) -> ElementProperties:
        """The element properties with the ice added.

        Args:
            p: the blade's element properties.

        Returns:
            The changed :class:`~jaxrotor.structure.ElementProperties`.

        Raises:
            InputError: an element index outside the blade.
        """
        els = jnp.asarray(_idx("IceAccretion", self.elements, p.n_elements))
        rho = p.mass_density.at[els].set(p.mass_density[els] * self.mass_factor + self.added_mass_density)
        return eqx.tree_at(lambda q: q.mass_density, p, rho)


class StiffnessLoss(eqx.Module):
    r"""Reduced bending stiffness on some elements of one blade: $EI\, (1 - \text{fraction})$.

    Attributes:
        blade: the blade, 0-based (static).
        elements: the elements, 0-based, a tuple (static; an int is taken as one element).
        flap_fraction: flapwise stiffness lost, in [0, 0.999999].
        edge_fraction: edgewise stiffness lost, in [0, 0.999999].
    """

    blade: int = eqx.field(static=True)
    elements: tuple = eqx.field(static=True)
    flap_fraction: Float[Array, ""]
    edge_fraction: Float[Array, ""]

    def __init__(self, blade, elements, flap_fraction=0.0, edge_fraction=0.0):
        self.blade = int(blade)
        self.elements = tuple(int(e) for e in (elements if isinstance(elements, (tuple, list)) else (elements,)))
        self.flap_fraction = jnp.asarray(flap_fraction, float)
        self.edge_fraction = jnp.asarray(edge_fraction, float)

    def __check_init__(self):
        check.in_range("StiffnessLoss", "flap_fraction", self.flap_fraction, 0.0, 0.999999)
        check.in_range("StiffnessLoss", "edge_fraction", self.edge_fraction, 0.0, 0.999999)

    def apply(self, p: ElementProperties) -> ElementProperties:
        """The element properties with the stiffness reduced.

        Args:
            p: the blade's element properties.

        Returns:
            The changed :class:`~jaxrotor.structure.ElementProperties`.

        Raises:
            InputError: an element index outside the blade.
        """
        els = jnp.asarray(_idx("StiffnessLoss", self.elements, p.n_elements))
        ef = p.flap_stiffness.at[els].set(p.flap_stiffness[els] * (1.0 - self.flap_fraction))
        ee = p.edge_stiffness.at[els].set(p.edge_stiffness[els] * (1.0 - self.edge_fraction))
        return eqx.tree_at(lambda q: (q.flap_stiffness, q.edge_stiffness), p, (ef, ee))


class BilinearCrack(eqx.Module):
    """Breathing crack on one element of one blade (module docstring).

    Attributes:
        blade: the blade, 0-based (static).
        element: the element, 0-based (static).
        fraction: principal flap stiffness lost while the crack is open, in [0, 0.999999].
        side: +1 (crack on the upwind surface: open when the blade bends downwind) or -1
            (static).

    Raises:
        InputError: ``fraction`` out of range or ``side`` not one of 1, -1.
    """

    blade: int = eqx.field(static=True)
    element: int = eqx.field(static=True)
    fraction: Float[Array, ""]
    side: int = eqx.field(static=True, default=1)

    def __init__(self, blade, element, fraction=0.5, side=1):
        self.blade = int(blade)
        self.element = int(element)
        self.fraction = jnp.asarray(fraction, float)
        self.side = int(side)

    def __check_init__(self):
        check.in_range("BilinearCrack", "fraction", self.fraction, 0.0, 0.999999)
        check.one_of("BilinearCrack.side", self.side, (1, -1))


class PointMass(eqx.Module):
    r"""A concentrated mass on one blade (or one per blade) at a radius (module docstring).

    Attributes:
        blade: the blade, 0-based (static); ``None``: one mass on every blade, ``mass`` and
            ``radius`` of shape (B,).
        radius: $r_m$, m from the rotor apex (not from the blade root), in
            [hub radius, tip radius] (checked against the rotor when the model is built);
            scalar, or shape (B,) with ``blade=None``.
        mass: $m$, kg, >= 0; scalar, or shape (B,) with ``blade=None``.

    Raises:
        InputError: a negative or non-finite mass, a non-finite radius, or (with
            ``blade=None``) ``mass`` and ``radius`` of different shapes or not 1-D.
    """

    blade: int | None = eqx.field(static=True)
    radius: Float[Array, "..."]
    mass: Float[Array, "..."]

    def __init__(self, blade, radius, mass):
        self.blade = None if blade is None else int(blade)
        self.radius = jnp.asarray(radius, float)
        self.mass = jnp.asarray(mass, float)

    def __check_init__(self):
        check.nonnegative("PointMass", "mass", self.mass)
        check.finite("PointMass", "radius", self.radius)
        if self.blade is None:
            if self.mass.ndim != 1 or self.radius.shape != self.mass.shape:
                raise check.InputError(f"PointMass: with blade=None, mass and radius have shape (B,), got "
                                       f"{self.mass.shape} and {self.radius.shape}")
        elif self.mass.ndim or self.radius.ndim:
            raise check.InputError(f"PointMass: mass and radius of one blade are scalars, got shapes "
                                   f"{self.mass.shape} and {self.radius.shape}")

    def check_radius(self, hub_radius, tip_radius) -> None:
        """Check (concrete values only) that the mass lies on the blade.

        Args:
            hub_radius: m.
            tip_radius: m.

        Raises:
            InputError: a radius outside [hub_radius, tip_radius].
        """
        if check.is_concrete(self.radius) and check.is_concrete(hub_radius) and check.is_concrete(tip_radius):
            check.in_range("PointMass", "radius", self.radius, float(hub_radius), float(tip_radius))


def point_masses(faults, n_blades: int, hub_radius):
    """The point masses of some faults as per-blade arrays.

    Args:
        faults: the fault objects (only the :class:`PointMass` ones are used).
        n_blades: B.
        hub_radius: m (the radius given to the blades without that mass).

    Returns:
        ``None`` without a point mass, else ``(mass, radius)``, each shape (B, n) for the
        n point-mass faults (zero mass on the blades a fault does not touch).

    Raises:
        InputError: a point mass on a blade that does not exist, or ``blade=None`` with
            another number of values than blades.
    """
    cols = []
    for f in faults:
        if not isinstance(f, PointMass):
            continue
        if f.blade is None:
            if f.mass.shape != (n_blades,):
                raise check.InputError(f"PointMass.mass: one value per blade, shape ({n_blades},), got {f.mass.shape}")
            cols.append((f.mass, f.radius))
        else:
            if not 0 <= f.blade < n_blades:
                raise check.InputError(f"PointMass.blade: blade index {f.blade} outside 0..{n_blades - 1}")
            sel = jnp.arange(n_blades) == f.blade
            cols.append((jnp.where(sel, f.mass, 0.0), jnp.where(sel, f.radius, jnp.asarray(hub_radius, float))))
    if not cols:
        return None
    return jnp.stack([c[0] for c in cols], -1), jnp.stack([c[1] for c in cols], -1)


def apply_faults(base: ElementProperties, n_blades: int, faults=()):
    """Apply faults to the blades.

    Args:
        base: the intact blade's element properties.
        n_blades: B.
        faults: the fault objects.

    Returns:
        ``(props, cracks)``: the per-blade element properties (leading axis B) and the
        cracks ``{blade: (element, fraction, side)}``. :class:`PointMass` faults are
        skipped (:func:`point_masses`).

    Raises:
        InputError: a fault names a blade or element that does not exist, or a blade has
            two cracks.
    """
    per = [base] * n_blades
    cracks = {}
    for f in faults:
        if isinstance(f, PointMass):  # an operator change, not an element property: point_masses
            continue
        if not 0 <= f.blade < n_blades:
            raise check.InputError(f"{type(f).__name__}.blade: blade index {f.blade} outside 0..{n_blades - 1}")
        if isinstance(f, BilinearCrack):
            _idx("BilinearCrack", f.element, base.n_elements)
            if f.blade in cracks:
                raise check.InputError(f"BilinearCrack.blade: one crack per blade, blade {f.blade} has two")
            cracks[f.blade] = (f.element, f.fraction, f.side)
        else:
            per[f.blade] = f.apply(per[f.blade])
    props = jax.tree_util.tree_map(lambda *a: jnp.stack(a), *per)
    return props, cracks
