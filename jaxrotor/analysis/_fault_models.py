"""Fault kinds as parameters on every blade and element (the identification's unknowns):
each maps its parameters to the faults :func:`jaxrotor.system.build_system` takes."""

from __future__ import annotations

from typing import ClassVar

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ..control import PitchOffset
from ..structure import IceAccretion, PointMass, StiffnessLoss

# --- fault parametrisations ---------------------------------------------------------------------
class FaultModel(eqx.Module):
    r"""A fault kind as parameters $x_{b,k}$ on every blade $b$, ``n_parameters`` per blade.

    A new fault kind is a subclass with its ``faults`` and ``magnitudes``, registered in
    :data:`FAULT_MODELS`, and an identification strategy in :data:`_STRATEGIES`.

    Attributes:
        n_blades: B (static).
        n_elements: m, elements per blade (static).
    """

    kind: ClassVar[str] = ""
    magnitude_name: ClassVar[str] = ""
    n_blades: int = eqx.field(static=True)
    n_elements: int = eqx.field(static=True)

    @property
    def n_parameters(self) -> int:
        """Parameters per blade (m for the per-element kinds)."""
        return self.n_elements

    def faults(self, x) -> tuple:
        """The faults of parameters ``x``, shape (B, n_parameters) (traceable): structural
        ones and :class:`jaxrotor.control.PitchOffset`, as :func:`jaxrotor.system.build_system`
        takes them."""
        raise NotImplementedError

    def magnitudes(self, x) -> np.ndarray:
        """The user-facing magnitude of each parameter (``magnitude_name``), shape of ``x``."""
        raise NotImplementedError


class IceModel(FaultModel):
    r"""Ice: $x_{b,e} \ge 0$ = the element's added mass over its own mass, i.e. its mass
    density times ``mass_factor`` $= 1 + x_{b,e}$ (:class:`jaxrotor.structure.IceAccretion`;
    the CLI's ``--ice BLADE:ELEMENT:FACTOR``)."""

    kind: ClassVar[str] = "ice"
    magnitude_name: ClassVar[str] = "mass_factor"

    def faults(self, x):
        every = tuple(range(self.n_elements))
        return tuple(IceAccretion(b, every, mass_factor=(1.0 + x[b])[:, None]) for b in range(self.n_blades))

    def magnitudes(self, x):
        return 1.0 + np.asarray(x)


class StiffnessModel(FaultModel):
    r"""Stiffness loss: the element's bending stiffness (flap and edge) times
    $1 - \text{fraction} = e^{-x_{b,e}}$ (:class:`jaxrotor.structure.StiffnessLoss`; the
    CLI's ``--stiffness-loss BLADE:ELEMENT:FRACTION``): any $x \ge 0$ is a valid fraction in
    $[0, 1)$."""

    kind: ClassVar[str] = "stiffness"
    magnitude_name: ClassVar[str] = "stiffness_fraction"

    def faults(self, x):
        every = tuple(range(self.n_elements))
        frac = [(1.0 - jnp.exp(-x[b]))[:, None] for b in range(self.n_blades)]
        return tuple(StiffnessLoss(b, every, flap_fraction=f, edge_fraction=f) for b, f in enumerate(frac))

    def magnitudes(self, x):
        return 1.0 - np.exp(-np.asarray(x))


class PitchOffsetModel(FaultModel):
    r"""Pitch misalignment: $x_{b,0}$ = blade $b$'s pitch offset from the collective pitch,
    deg, of either sign (:class:`jaxrotor.control.PitchOffset`; the CLI's
    ``--pitch-offset BLADE:DEG``)."""

    kind: ClassVar[str] = "pitch-offset"
    magnitude_name: ClassVar[str] = "pitch_offset_deg"

    @property
    def n_parameters(self) -> int:
        return 1

    def faults(self, x):
        return (PitchOffset(None, jnp.deg2rad(x[:, 0])),)

    def magnitudes(self, x):
        return np.asarray(x)


class PointMassModel(FaultModel):
    r"""A concentrated mass on a blade: $x_{b,0} \ge 0$ its mass in units of
    ``mass_scale`` and $x_{b,1}$ its radius as $r = r_h + (R - r_h)\,\sigma(x_{b,1})$ (the
    logistic $\sigma$ keeps it on the blade; :class:`jaxrotor.structure.PointMass`, the
    CLI's ``--point-mass BLADE:RADIUS_M:KG``).

    Attributes:
        hub_radius: $r_h$, m (static).
        tip_radius: $R$, m (static).
        mass_scale: kg per unit of $x_{b,0}$ (static).
    """

    kind: ClassVar[str] = "point-mass"
    magnitude_name: ClassVar[str] = "added_mass_kg"
    hub_radius: float = eqx.field(static=True, default=0.0)
    tip_radius: float = eqx.field(static=True, default=1.0)
    mass_scale: float = eqx.field(static=True, default=100.0)

    @property
    def n_parameters(self) -> int:
        return 2

    def radius(self, u):
        """$r(u)$, m."""
        return self.hub_radius + (self.tip_radius - self.hub_radius) * jax.nn.sigmoid(u)

    def position(self, radius) -> float:
        """$u(r)$, the inverse of :meth:`radius` (concrete)."""
        s = np.clip((radius - self.hub_radius) / (self.tip_radius - self.hub_radius), 1e-6, 1 - 1e-6)
        return float(np.log(s / (1.0 - s)))

    def faults(self, x):
        return (PointMass(None, self.radius(x[:, 1]), self.mass_scale * x[:, 0]),)

    def magnitudes(self, x):
        return self.mass_scale * np.asarray(x)[..., 0]


#: fault kind -> its :class:`FaultModel`
FAULT_MODELS = {"ice": IceModel, "stiffness": StiffnessModel, "pitch-offset": PitchOffsetModel,
                "point-mass": PointMassModel}

#: the kinds ``fault="auto"`` compares (a point mass is the concentrated form of a mass
#: fault: ``"point-mass"`` refines ice's answer when asked for)
AUTO_KINDS = ("ice", "stiffness", "pitch-offset")
