r"""A blade that breaks: the structural model after the outer part of one blade is lost
(thesis 6.4).

Node numbering (the thesis' reading, stated here because the thesis is ambiguous in
places): a blade of $m$ elements has nodes $0 \dots m$ from the root, node 0 the clamped
root (the thesis' "15 elements and thus 15 nodes" counts the free nodes $1 \dots m$), node
$n$ the outer end of element $n$ (1-based elements). A break at node $n$ keeps elements
$1 \dots n$: the blade's new tip is node $n$, at radius
$r_b = r_{hub} + n L / m$. The same number in Python and on the command line.

After the break the blade is the FEM of its first $n$ elements, re-assembled (its mass,
bending stiffness, centrifugal and gravity stiffening from the mass that is left, the
rotor-elastic coupling vectors, the rotor inertia $\int \rho r^2$ and the Rayleigh damping
$C = \alpha M + \beta K$ with the intact blade's $\alpha$, $\beta$). The state keeps its
shape: the nodal DOFs of the lost nodes $n+1 \dots m$ stay in the FEM vector, decoupled
(unit mass, no stiffness, no load), at zero. A reduced model's broken blade takes the
first flap and edge modes of the short blade (same count as before; the assumed-mode
ElastoDyn shapes of the full blade do not describe a blade of another length), padded with
zeros on the lost DOFs.

The state across the break (:func:`break_state_map`): the remaining part's nodal
displacements and velocities are continuous, so the new coordinates are the mass-weighted
least-squares fit $q' = M'^{-1} \Phi'^T M_{fem} P\, \Phi q$ of the old deflection $\Phi q$
restricted ($P$) to the kept DOFs (exact for the FEM, where $\Phi = \Phi' = I$). The rotor
speed and azimuth are continuous; the lost part leaves with its own momentum, so the
remaining rotor's angular momentum drops by the part's share and its kinetic, strain and
gravitational energy leaves the system
(:func:`jaxrotor.system.energy_balance` reports it).

??? cite "References"

    - D. Ju, "Modeling of a Wind Turbine Rotor-Blade System and its Applications", PhD
      thesis, University of Calgary, 2017, doi:10.11575/PRISM/26945, ch. 6.4.
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from .. import _validate as check
from . import elements as el
from ._modal import blade_modes
from ._operators import BladeOperators, RotorModel, fem_operators, with_rayleigh_damping


class BrokenBlade(eqx.Module):
    """The outer part of one blade lost at a time during a run (module docstring).

    Attributes:
        blade: the blade, 0-based (static).
        node: the node where it breaks, counted from the root node 0 (static): the blade
            keeps elements ``0 .. node - 1`` (0-based), 1 <= node < the element count.
        time: when it breaks, s (static: the run is integrated in two segments).

    Raises:
        InputError: ``node`` < 1 or ``time`` not finite (the element count is checked when
            the model is built).
    """

    blade: int = eqx.field(static=True)
    node: int = eqx.field(static=True)
    time: float = eqx.field(static=True)

    def __init__(self, blade, node, time):
        self.blade = int(blade)
        self.node = int(node)
        self.time = float(time)

    def __check_init__(self):
        if self.node < 1:
            raise check.InputError(f"BrokenBlade.node: must be >= 1 (node 0 is the root), got {self.node!r}")
        if not np.isfinite(self.time):
            raise check.InputError(f"BrokenBlade.time: must be finite, got {self.time!r}")


def _kept_dofs(n_elements: int, node: int) -> np.ndarray:
    """Indices of the kept nodal DOFs in the FEM vector ``[flap (2 m), edge (2 m)]``."""
    return np.concatenate([np.arange(2 * node), 2 * n_elements + np.arange(2 * node)])


def _pad(ops: BladeOperators, kept: np.ndarray, n: int) -> BladeOperators:
    """Operators of the kept DOFs placed in an ``n``-DOF vector; the other DOFs get unit
    mass and nothing else."""
    ix = jnp.asarray(kept)
    mat = lambda a: jnp.zeros((n, n)).at[ix[:, None], ix[None, :]].set(a)
    vec = lambda v: jnp.zeros((n,)).at[ix].set(v)
    lost = jnp.ones((n,)).at[ix].set(0.0)
    return BladeOperators(
        mass=mat(ops.mass) + jnp.diag(lost), mass_ff=mat(ops.mass_ff), mass_ee=mat(ops.mass_ee),
        mass_fe=mat(ops.mass_fe), stiffness=mat(ops.stiffness), centrifugal=mat(ops.centrifugal),
        gravity_geometric=mat(ops.gravity_geometric), damping=mat(ops.damping),
        coupling_f=vec(ops.coupling_f), coupling_e=vec(ops.coupling_e), weight_f=vec(ops.weight_f),
        weight_e=vec(ops.weight_e), shape_mass_f=vec(ops.shape_mass_f), shape_mass_e=vec(ops.shape_mass_e),
        shape_first_f=vec(ops.shape_first_f), shape_first_e=vec(ops.shape_first_e),
        tip_f=vec(ops.tip_f), tip_e=vec(ops.tip_e),
        crack_stiffness=mat(ops.crack_stiffness), crack_curvature=vec(ops.crack_curvature),
        basis=jnp.eye(n), blade_mass=ops.blade_mass, first_moment=ops.first_moment, inertia=ops.inertia,
        alpha=ops.alpha, beta=ops.beta,
    )


def _short_blade(props: el.ElementProperties, node: int) -> el.ElementProperties:
    m = props.n_elements
    cut = lambda a: a[:node]
    return el.ElementProperties(hub_radius=props.hub_radius, length=props.length * node / m,
                                mass_density=cut(props.mass_density), flap_stiffness=cut(props.flap_stiffness),
                                edge_stiffness=cut(props.edge_stiffness), twist=cut(props.twist))


def _short_operators(fem: RotorModel, blade: int, node: int) -> BladeOperators:
    """The broken blade's own FEM operators (4 ``node`` DOFs)."""
    props = jax.tree_util.tree_map(lambda a: a[blade], fem.elements)
    intact = fem.blade(blade)
    short = fem_operators(_short_blade(props, node), fem.options)
    # a crack inside the kept part: its element matrices are local to the element, so the
    # kept DOFs' block of the intact ones is exact (a crack beyond the break is lost with it)
    ix = jnp.asarray(_kept_dofs(props.n_elements, node))
    short = eqx.tree_at(lambda o: (o.crack_stiffness, o.crack_curvature), short,
                        (intact.crack_stiffness[ix[:, None], ix[None, :]], intact.crack_curvature[ix]))
    return with_rayleigh_damping(short, intact.alpha, intact.beta)


def broken_fem_blade(fem: RotorModel, blade: int, node: int) -> BladeOperators:
    """The FEM operators of a blade broken at ``node``, in the intact blade's DOF vector.

    Args:
        fem: the full FEM :class:`RotorModel` before the break (faults applied).
        blade: the blade, 0-based.
        node: the break node (:class:`BrokenBlade`).

    Returns:
        The padded :class:`BladeOperators` (module docstring), 4 m DOFs.
    """
    m = fem.elements.mass_density.shape[-2]
    return _pad(_short_operators(fem, blade, node), _kept_dofs(m, node), 4 * m)


def break_blade(fem: RotorModel, before: RotorModel, brk: BrokenBlade, n_flap: int | None = None,
                n_edge: int | None = None, rotor_speed=0.0, pitch=0.0) -> tuple[RotorModel, Float[Array, "k k"]]:
    r"""The rotor model after a blade break and the map of the broken blade's coordinates.

    Args:
        fem: the full FEM :class:`RotorModel` before the break (faults applied).
        before: the model integrated before the break: ``fem`` itself or its reduction.
        brk: the :class:`BrokenBlade`.
        n_flap: flap modes of the broken blade for a reduced ``before`` (None: the FEM).
        n_edge: edge modes of the broken blade for a reduced ``before``.
        rotor_speed: rotor speed of the broken blade's mode shapes, rad/s.
        pitch: pitch of the broken blade's mode shapes, rad.

    Returns:
        ``(after, state_map)``: the :class:`RotorModel` after the break (the other blades
        unchanged) and $T$, shape (k, k): the broken blade's coordinates after the break are
        $T q$ and their rates $T \dot q$ (module docstring).

    Raises:
        InputError: the blade or node does not exist.
    """
    m = fem.elements.mass_density.shape[-2]
    if not 0 <= brk.blade < fem.n_blades:
        raise check.InputError(f"BrokenBlade.blade: blade index {brk.blade} outside 0..{fem.n_blades - 1}")
    if not 1 <= brk.node < m:
        raise check.InputError(f"BrokenBlade.node: node {brk.node} outside 1..{m - 1} (node {m} is the intact tip)")
    kept = _kept_dofs(m, brk.node)
    short = _short_operators(fem, brk.blade, brk.node)
    padded = _pad(short, kept, 4 * m)
    if n_flap is None:
        new = padded
    else:
        res = blade_modes(short, fem.options, rotor_speed, pitch)
        phi = jnp.zeros((4 * m, n_flap + n_edge)).at[jnp.asarray(kept)].set(
            res.shapes[:, res.mode_indices(n_flap, n_edge)])
        new = padded.project(phi)
    mask = np.zeros(4 * m)
    mask[kept] = 1.0
    kept_mass = padded.mass * mask[:, None] * mask[None, :]  # the kept part's mass, FEM DOFs
    state_map = jnp.linalg.solve(new.mass, new.basis.T @ kept_mass @ before.blade(brk.blade).basis)
    blades = jax.tree_util.tree_map(lambda all_, one: all_.at[brk.blade].set(one), before.blades, new)
    return eqx.tree_at(lambda md: md.blades, before, blades), state_map


def break_radius(fem: RotorModel, brk: BrokenBlade) -> Float[Array, ""]:
    """The radius of the broken blade's new tip, m from the rotor apex.

    Args:
        fem: the FEM :class:`RotorModel`.
        brk: the :class:`BrokenBlade`.

    Returns:
        $r_b = r_{hub} + n L / m$, m.
    """
    props = jax.tree_util.tree_map(lambda a: a[brk.blade], fem.elements)
    return props.hub_radius + props.length * brk.node / props.n_elements
