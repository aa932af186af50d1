r"""The coupled aeroelastic rotor-blade system (thesis ch. 3.3.4 and 4.1) and its
right-hand side.

At every evaluation, for the state (azimuth $\psi$, rotor speed $\Omega$, blade
coordinates $q$, $\dot q$) at time $t$:

1. wind at every blade section's rotating position: blade $j$ at azimuth
   $\psi_j = \psi + 2 \pi j / B$ puts the section at radius $r$ at $y = -r \sin\psi_j$,
   $z = z_{hub} + r \cos\psi_j$ (OpenFAST: azimuth 0 with blade 1 up, the rotor turning
   clockwise seen from upwind, InflowWind's $y$ to the left looking downwind);
2. blade elastic velocities at the sections, out of plane $\dot x$ (downwind) and in plane
   $\dot y$ (direction of rotation), from the shape functions (fluid-structure
   interaction, thesis Eq. 2.26): relative inflow $v_x = u - \dot x$,
   $v_y = \Omega r + u_t + \dot y$, with $u$ the wind normal to the rotor plane and
   $u_t = v \cos\psi_j + w \sin\psi_j$ its lateral and vertical components in the plane
   against the rotation (:func:`section_wind`; AeroDyn's, not in the thesis);
3. steady BEMT per blade (:func:`jaxrotor.aero.solve_sections`) or the generalized dynamic
   wake (:func:`jaxrotor.aero.gdw_section_loads`) -> normal and tangential loads per unit
   length, projected to generalized forces and rotor torque by the shape functions (thesis
   Eq. 3.31, :func:`jaxrotor.structure.project_distributed_loads`, precomputed as matrices
   by :func:`prepare`);
4. generator torque (ServoDyn simple variable-speed law; with a closed-loop controller
   that has ROSCO's region 3, one read from a ``DISCON.IN``, rated torque while the pitch
   is up; at constant power above rated on the filtered speed:
   :func:`jaxrotor.control.loop_torque`) on the high-speed shaft, referred
   to the rotor through the gearbox ratio $N$: $T_{lss} = N T_{gen}$; the generator
   inertia enters the rotor inertia as $N^2 J_{gen}$ (rigid drivetrain, as in the thesis);
   with a DC generator (:class:`jaxrotor.control.DCGenerator`, thesis Eqs. 6.1-6.2) its
   current and voltage follow from that torque (one-way), or the current follows the
   torque law's reference through a current loop (its lag behind the reference a state)
   and the generator torque is $K_t I + K_f \omega$ (two-way, ``coupled=True``);
5. the rotor/blade equations of motion (thesis Eq. 3.35,
   :func:`jaxrotor.structure.accelerations`); from the accelerations, the blade root
   bending moments by force summation (:func:`jaxrotor.structure.root_moments`).

The blade deflection does not move the sections in the wind field (small deflections).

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
from ..aero import (AbstractInductionSolver, BEMOptions, GDWOptions, InflowAngleBracket, InflowAngleTable, gdw_section_loads, load_radii,
                    loads_at_load_radii, section_radius, solve_sections)
from ..control import (BaselineController, DCGenerator, PitchSchedule, controller_rates, current_rate,
                       current_reference, dc_generator_outputs, dc_generator_torque, generator_torque, loop_torque,
                       needs_wind_estimate, terminal_voltage)
from ..structure import (BrokenBlade, RotorModel, accelerations, blade_azimuths, element_shape_at,
                         project_distributed_loads, root_moments, tip_deflection)
from ..turbine import Turbine
from ..wind import AbstractWindField
from ._state import SystemState

INFLOW_MODELS = ("bemt", "gdw")
"""The choices of ``RotorSystem.inflow_model``."""


class CouplingOptions(eqx.Module):
    """Switches of the aeroelastic coupling (static).

    The structural switches (gravity, centrifugal stiffening, rotor-elastic coupling, ...)
    are in :class:`jaxrotor.structure.StructureOptions`.

    Attributes:
        fsi: blade elastic velocities in the BEM inflow (thesis Eq. 2.26), and the wind
            sampled at the blades' deflected downwind position (:func:`section_wind`).
        aerodynamics: aerodynamic loads on (off: a rotor spinning in vacuum).
        generator: generator torque on (off: free-wheeling rotor).
    """

    fsi: bool = eqx.field(static=True, default=True)
    aerodynamics: bool = eqx.field(static=True, default=True)
    generator: bool = eqx.field(static=True, default=True)


class BladeBreak(eqx.Module):
    r"""A blade break during a run (thesis 6.4): what the system becomes at ``fault.time``.

    Made by :func:`jaxrotor.system.build_system` from a
    :class:`jaxrotor.structure.BrokenBlade` fault (its module states the node numbering,
    the structural model after the break and the state map).
    :func:`jaxrotor.system.simulate` integrates up to the break, maps the state and goes on
    with :func:`after_break`.

    Attributes:
        fault: the :class:`jaxrotor.structure.BrokenBlade` (blade, node, time; static).
        structure: the structural model after the break (same shapes as before).
        state_map: $T$: the broken blade's coordinates after the break are $T q$, shape
            (k, k).
        tip_radius: the broken blade's new tip radius $r_b$, m: its sections beyond it
            carry no load.
    """

    fault: BrokenBlade = eqx.field(static=True)
    structure: RotorModel
    state_map: Float[Array, "k k"]
    tip_radius: Float[Array, ""]


class RotorSystem(eqx.Module):
    r"""The coupled rotor-blade system, as its primary inputs only.

    A pytree: differentiable in every array, ``vmap``-able over any of them. Its
    right-hand side (:func:`evaluate`, :func:`vector_field`) is the coupled model of the
    module docstring: BEMT or GDW aerodynamics on the elastic blades, the generator torque
    law and the rotor/blade equations of motion (thesis Eq. 3.35); the state is a
    :class:`SystemState`. Build one from a turbine with
    :func:`jaxrotor.system.build_system` and integrate it with
    :func:`jaxrotor.system.simulate`.

    Nothing here is derived from anything else: the arrays the right-hand side needs that
    follow from these inputs (section radii, shape and load-projection matrices, the mass
    inverses, the drivetrain inertia on the rotor) are computed by :func:`prepare`, once per
    solve, inside the traced computation. So a changed input (a sweep's ``where``, a
    gradient, a ``tree_at``) can never leave a derived array stale, and the generator
    inertia is counted exactly once.

    Attributes:
        turbine: aerodynamic data, drivetrain and controller (the drivetrain's generator
            inertia enters the rotor inertia as $N^2 J_{gen}$, in :func:`prepare`).
        structure: the structural model (full FEM or reduced); its ``hub_inertia`` is the
            hub's alone.
        wind: the wind field.
        pitch: the collective pitch schedule, with the blades' pitch offsets
            (``pitch.blade_offset``, :class:`jaxrotor.control.PitchSchedule`).
        coupling: :class:`CouplingOptions`.
        bem_options: the steady BEMT corrections (also those of the GDW's BEMT parts).
        bem_solver: the induction solver (an unbuilt
            :class:`jaxrotor.aero.InflowAngleTable` is built by :func:`prepare`, once per
            solve; a built one is checked against the turbine's sections there).
        inflow_model: ``"bemt"`` (steady BEMT at every evaluation) or ``"gdw"`` (Peters-He
            generalized dynamic wake, thesis ch. 2.2: the state carries the wake states,
            :mod:`jaxrotor.aero.gdw`).
        gdw_options: the GDW switches (:class:`jaxrotor.aero.GDWOptions`).
        structural_model: a label of how ``structure`` was built (``"reduced"``, ``"fem"``,
            ``"elastodyn"``, ``"custom"``), for the outputs only: the default ODE solver
            follows the structure's stiffness (:func:`jaxrotor.system.default_solver`).
        blade_tip_radius: the radius beyond which each blade carries no aerodynamic load,
            m, shape (B,) (a broken blade), or None (every section loaded).
        blade_break: a :class:`BladeBreak` during the run, or None. It is built with the
            structure (:func:`jaxrotor.system.build_system`): rebuild the system after
            changing the structure.
        dc_generator: a DC generator model (:class:`jaxrotor.control.DCGenerator`): its
            current and voltage are outputs (``coupled=False``, the thesis' one-way model)
            or the current is a state (its lag behind the reference,
            :class:`SystemState` ``current_lag``) and its torque acts on the rotor
            (``coupled=True``); None (default): the torque law alone. Its inertia is the
            drivetrain's ``generator_inertia``.
        controller: a closed-loop :class:`jaxrotor.control.BaselineController` (its torque
            law instead of the turbine's, its PI the collective pitch: the state carries
            its :class:`jaxrotor.control.ControllerState`; ``pitch`` then gives the
            initial pitch and the blades' offsets only), or None (default): the pitch
            schedule and the turbine's torque law, open loop.

    Raises:
        InputError: (at construction) no drivetrain, no controller with the generator on,
            an unknown inflow model, the GDW with AeroDyn's end nodes, a structure or pitch
            offsets with another number of blades than the turbine, or a DC generator with
            the generator off.

    ??? cite "References"

        - D. Ju, "Modeling of a Wind Turbine Rotor-Blade System and its Applications",
          PhD thesis, University of Calgary, 2017, doi:10.11575/PRISM/26945.
    """

    turbine: Turbine
    structure: RotorModel
    wind: AbstractWindField
    pitch: PitchSchedule
    coupling: CouplingOptions = eqx.field(static=True, default=CouplingOptions())
    bem_options: BEMOptions = eqx.field(static=True, default=BEMOptions())
    bem_solver: AbstractInductionSolver = InflowAngleBracket()
    inflow_model: str = eqx.field(static=True, default="bemt")
    gdw_options: GDWOptions = eqx.field(static=True, default=GDWOptions())
    structural_model: str = eqx.field(static=True, default="custom")
    blade_tip_radius: Float[Array, " B"] | None = None
    blade_break: BladeBreak | None = None
    dc_generator: DCGenerator | None = None
    controller: BaselineController | None = None

    def __check_init__(self):
        check.one_of("RotorSystem.inflow_model", self.inflow_model, INFLOW_MODELS)
        name = self.turbine.name
        if self.turbine.drivetrain is None:
            raise check.InputError(f"Turbine({name!r}).drivetrain: required for a simulation, got None")
        if self.coupling.generator and self.turbine.controller is None:
            raise check.InputError(f"Turbine({name!r}).controller: required with the generator on, got None")
        if self.inflow_model == "gdw" and self.bem_options.end_nodes != "ccblade":
            raise check.InputError("RotorSystem.bem_options.end_nodes: the GDW inflow supports 'ccblade' only, got "
                                   f"{self.bem_options.end_nodes!r}")
        if self.dc_generator is not None and not self.coupling.generator:
            raise check.InputError("RotorSystem.dc_generator: needs the generator on (CouplingOptions.generator), "
                                   "got the generator off")
        if self.structure.n_blades != self.turbine.rotor.n_blades:
            raise check.InputError(f"RotorSystem.structure: {self.structure.n_blades} blades for a turbine with "
                                   f"{self.turbine.rotor.n_blades}")
        if self.blade_break is not None and self.blade_break.structure.n_dof != self.structure.n_dof:
            raise check.InputError(f"RotorSystem.blade_break.structure: {self.blade_break.structure.n_dof} "
                                   f"coordinates per blade, the structure has {self.structure.n_dof}: rebuild it")
        if self.controller is not None and self.pitch.times.shape[0] > 1:
            raise check.InputError("RotorSystem.pitch: with a closed-loop controller the pitch schedule gives the "
                                   f"initial pitch only, got a schedule of {self.pitch.times.shape[0]} points")
        off = self.pitch.blade_offset
        if off is not None and off.shape != (self.turbine.rotor.n_blades,):
            raise check.InputError(f"RotorSystem.pitch.blade_offset: shape {off.shape} for a turbine with "
                                   f"{self.turbine.rotor.n_blades} blades")

    @property
    def n_blades(self) -> int:
        """Number of blades B."""
        return self.structure.n_blades

    @property
    def n_dof(self) -> int:
        """Generalized coordinates per blade k."""
        return self.structure.n_dof

    @property
    def radius(self) -> Float[Array, " P"]:
        """BEM section radii, m, shape (P,) (:func:`jaxrotor.aero.section_radius`)."""
        return section_radius(self.turbine, self.bem_options)


class PreparedSystem(eqx.Module):
    r"""A :class:`RotorSystem` with the arrays its right-hand side derives from it.

    Made by :func:`prepare`; what the vector field, the step controller's Jacobian
    (:class:`jaxrotor.system.StructuralJacobian`) and the outputs receive. The primary
    inputs (``turbine``, ``wind``, ``pitch``, ``coupling``, ...) read through to
    ``system``.

    The load projection of thesis Eq. 3.31 is linear in the loads, so it is held as
    matrices: for loads $p_x$ (out of plane), $p_y$ (in plane) given at the P2 radii of
    :func:`jaxrotor.aero.load_radii`, the generalized forces are

    $$F = L_f\, (c\, p_x + s\, p_y) + L_e\, (-s\, p_x + c\, p_y)$$

    ($c$, $s$ the cosine and sine of each blade's pitch; $L_f$ = ``load_flap``, $L_e$ =
    ``load_edge``) and the blade torque is ``load_torque`` $\cdot\, p_y$.

    Attributes:
        system: the primary inputs.
        structure: ``system.structure`` with the drivetrain-equivalent inertia
            $N^2 J_{gen}$ added to the hub's (rigid drivetrain, as in the thesis).
        radius: BEM section radii, m, shape (P,).
        shape_flap: flap displacement at each section per unit of the blade coordinates,
            shape (B, P, k).
        shape_edge: edge displacement at each section per unit of the blade coordinates,
            shape (B, P, k).
        load_flap: $L_f$, m, shape (B, k, P2).
        load_edge: $L_e$, m, shape (B, k, P2).
        load_torque: the blade torque per unit in-plane load at each load radius, m^2,
            shape (B, P2).
        mass_inverse: inverse of each blade's (constant) mass matrix, shape (B, k, k).
        bem_solver: ``system.bem_solver``; an :class:`jaxrotor.aero.InflowAngleTable` with
            its table built and checked for ``turbine`` (with the aerodynamics on).
        section_mask: 1 where a section carries load, 0 beyond a broken blade's tip, shape
            (B, P), or None (all loaded).
    """

    system: RotorSystem
    structure: RotorModel
    radius: Float[Array, " P"]
    shape_flap: Float[Array, "B P k"]
    shape_edge: Float[Array, "B P k"]
    load_flap: Float[Array, "B k P2"]
    load_edge: Float[Array, "B k P2"]
    load_torque: Float[Array, "B P2"]
    mass_inverse: Float[Array, "B k k"]
    bem_solver: AbstractInductionSolver
    section_mask: Float[Array, "B P"] | None = None

    # the primary inputs, read through
    turbine = property(lambda self: self.system.turbine)
    wind = property(lambda self: self.system.wind)
    pitch = property(lambda self: self.system.pitch)
    coupling = property(lambda self: self.system.coupling)
    bem_options = property(lambda self: self.system.bem_options)
    inflow_model = property(lambda self: self.system.inflow_model)
    gdw_options = property(lambda self: self.system.gdw_options)
    dc_generator = property(lambda self: self.system.dc_generator)
    controller = property(lambda self: self.system.controller)
    n_blades = property(lambda self: self.system.n_blades)
    n_dof = property(lambda self: self.system.n_dof)


def prepare(system: RotorSystem | PreparedSystem) -> PreparedSystem:
    """The arrays the right-hand side derives from the primary inputs.

    Pure and cheap: :func:`jaxrotor.system.simulate` calls it once per solve, inside the
    traced computation, so gradients flow through it.

    Args:
        system: the system; a :class:`PreparedSystem` is returned as it is.

    Returns:
        The :class:`PreparedSystem`.
    """
    if isinstance(system, PreparedSystem):
        return system
    dt = system.turbine.drivetrain
    structure = eqx.tree_at(lambda s: s.hub_inertia, system.structure,
                            system.structure.hub_inertia + dt.gearbox_ratio**2 * dt.generator_inertia)
    radius = section_radius(system.turbine, system.bem_options)
    flap, edge = section_shapes(structure, radius)
    lf, le, lt = load_matrices(structure, load_radii(system.turbine, system.bem_options))
    mask = None
    if system.blade_tip_radius is not None:
        # a section at the broken tip itself (to round-off) keeps its load
        mask = (radius[None, :] <= system.blade_tip_radius[:, None] * (1.0 + 1e-12)).astype(radius.dtype)
    solver = system.bem_solver
    if isinstance(solver, InflowAngleTable) and system.coupling.aerodynamics:
        if not solver.built:
            solver = solver.build(system.turbine, system.bem_options)
        solver = solver.checked(system.turbine, system.bem_options)
    return PreparedSystem(system=system, structure=structure, radius=radius, shape_flap=flap, shape_edge=edge,
                          load_flap=lf, load_edge=le, load_torque=lt, bem_solver=solver,
                          mass_inverse=jnp.linalg.inv(structure.blades.mass), section_mask=mask)


def after_break(system: RotorSystem) -> RotorSystem:
    """The system after its blade break: the broken structure, the lost sections unloaded.

    Args:
        system: a system with a ``blade_break``.

    Returns:
        The :class:`RotorSystem` after the break (``blade_break`` None).
    """
    import dataclasses

    brk = system.blade_break
    tip = jnp.broadcast_to(system.turbine.rotor.tip_radius, (system.n_blades,)).astype(float)
    if system.blade_tip_radius is not None:
        tip = system.blade_tip_radius
    tip = tip.at[brk.fault.blade].set(brk.tip_radius)
    return dataclasses.replace(system, structure=brk.structure, blade_tip_radius=tip, blade_break=None)


def before_break(system: RotorSystem) -> RotorSystem:
    """The system before its blade break (``blade_break`` None).

    Args:
        system: the system.

    Returns:
        The :class:`RotorSystem` without the break event.
    """
    import dataclasses

    return dataclasses.replace(system, blade_break=None)


def section_shapes(structure: RotorModel, radius: Float[Array, " P"]):
    """Flap and edge displacement at some radii per unit of each blade's coordinates.

    Args:
        structure: the :class:`jaxrotor.structure.RotorModel`.
        radius: radii from the rotor apex, m, shape (P,).

    Returns:
        ``(flap, edge)``, each shape (B, P, k).
    """

    def one(props, ops):
        rows = element_shape_at(props, radius - props.hub_radius)  # (P, 2m)
        n = rows.shape[1]
        return rows @ ops.basis[:n], rows @ ops.basis[n:]

    return jax.vmap(one)(structure.elements, structure.blades)


def load_matrices(structure: RotorModel, radii: Float[Array, " P"]):
    """:func:`jaxrotor.structure.project_distributed_loads` at zero pitch as matrices (it is
    linear in the loads).

    At zero pitch $F$ = ``load_flap`` $p_x$ + ``load_edge`` $p_y$ (see
    :class:`PreparedSystem`).

    Args:
        structure: the :class:`jaxrotor.structure.RotorModel`.
        radii: the radii where the loads are given, m, shape (P,).

    Returns:
        ``(load_flap, load_edge, load_torque)``, shapes (B, k, P), (B, k, P), (B, P).
    """
    nb, p = structure.n_blades, radii.shape[0]
    zero = jnp.zeros((nb, p))

    def project(px, py):
        return project_distributed_loads(structure, radii, px, py, 0.0)

    (fx, fy), (tx, ty) = jax.jacfwd(project, argnums=(0, 1))(zero, zero)
    # fx: (B, k, B, P) -> per-blade diagonal blocks
    idx = jnp.arange(nb)
    return fx[idx, :, idx, :], fy[idx, :, idx, :], ty[idx, idx, :]


class Loads(eqx.Module):
    """What one evaluation of the system computes besides the derivative (all SI).

    Attributes:
        pitch: blade pitch, rad: the collective pitch (scalar), or each blade's, shape (B,),
            when the schedule has blade offsets (``PitchSchedule.blade_offset``).
        wind: free wind at the sections, m/s, shape (B, P).
        inflow_angle: inflow angle, rad, shape (B, P).
        angle_of_attack: angle of attack, rad, shape (B, P).
        axial_induction: axial induction factor, shape (B, P).
        tangential_induction: tangential induction factor, shape (B, P).
        normal_load: load per unit span normal to the rotor plane, N/m, shape (B, P).
        tangential_load: load per unit span in the rotor plane, N/m, shape (B, P).
        blade_torque: aerodynamic torque of each blade about the rotor axis, N m, shape
            (B,).
        blade_thrust: aerodynamic thrust of each blade, N, shape (B,).
        generator_speed: high-speed shaft speed, rad/s.
        generator_torque: generator torque on the high-speed shaft, N m.
        aero_power: rate of work of the aerodynamic loads (rotor and blade motion), W.
        generator_power_shaft: mechanical power taken by the generator, W.
        damping_power: dissipated by structural damping, W.
        tip_oop: tip deflection out of plane (downwind), m, shape (B,).
        tip_ip: tip deflection in plane (direction of rotation), m, shape (B,).
        root_flap_moment: flapwise blade root bending moment (OpenFAST ``RootMyb``, about
            ElastoDyn's $y_b$ axis: positive for downwind loads), N m, shape (B,), by force
            summation of the aerodynamic, gravity, inertial and centrifugal loads
            (:func:`jaxrotor.structure.root_moments`).
        root_edge_moment: edgewise blade root bending moment (OpenFAST ``RootMxb``, about
            $x_b$: positive for edgewise loads towards the leading edge, the direction of
            rotation at zero pitch), N m, shape (B,).
        generator_current: DC generator current, A (None without a DC generator).
        generator_voltage: DC generator terminal voltage, V (None without a DC
            generator).
    """

    pitch: Float[Array, ""] | Float[Array, " B"]
    wind: Float[Array, "B P"]
    inflow_angle: Float[Array, "B P"]
    angle_of_attack: Float[Array, "B P"]
    axial_induction: Float[Array, "B P"]
    tangential_induction: Float[Array, "B P"]
    normal_load: Float[Array, "B P"]
    tangential_load: Float[Array, "B P"]
    blade_torque: Float[Array, " B"]
    blade_thrust: Float[Array, " B"]
    generator_speed: Float[Array, ""]
    generator_torque: Float[Array, ""]
    aero_power: Float[Array, ""]
    generator_power_shaft: Float[Array, ""]
    damping_power: Float[Array, ""]
    tip_oop: Float[Array, " B"]
    tip_ip: Float[Array, " B"]
    root_flap_moment: Float[Array, " B"]
    root_edge_moment: Float[Array, " B"]
    generator_current: Float[Array, ""] | None = None
    generator_voltage: Float[Array, ""] | None = None


def section_wind(system: RotorSystem | PreparedSystem, t, azimuth, out_of_plane=None):
    r"""The free wind at every section's rotating position, resolved on the rotor axes.

    $y = -r \sin\psi_j$, $z = z_{hub} + r \cos\psi_j$ (module docstring), and downwind
    $x = x_{apex} + \delta_x$: the rotor apex ``overhang cos(shaft_tilt)`` from the tower
    axis (:attr:`jaxrotor.turbine.Rotor.apex_x`) plus the section's out-of-plane
    deflection $\delta_x$, where InflowWind samples the deflected blade nodes. Only a
    turbulent field depends on $x$ (its frozen turbulence reaches $x$ a time $x/U$ after
    the tower axis). Measured against OpenFAST on a shared 600 s turbulent field: sampling
    at $x = 0$ instead (WindPACT's apex is 3.3 m upwind, 0.22 s at 15 m/s) made the flap
    root moment's correlation with OpenFAST's 0.971 instead of 0.999 and its DEL 2.7 % high
    instead of 1.4 % (``benchmarks/bench_openfast_turbulence.py``). The in-plane deflection
    is not added to $y$, $z$ (0.1-0.3 m on a grid of 14 m). Of the wind
    components $(u, v, w)$ (downwind, lateral to the left looking downwind, up), $u$ is
    normal to the rotor plane and
    $u_t = v \cos\psi_j + w \sin\psi_j = -\mathbf{V} \cdot \mathbf{e}_t$ is the
    in-plane part against the direction of rotation
    $\mathbf{e}_t = (0, -\cos\psi_j, -\sin\psi_j)$: it adds to $\Omega r$ in the
    section's in-plane inflow, as in AeroDyn (which also drops the radial part
    $-v \sin\psi_j + w \cos\psi_j$ from the BEM). The thesis uses $u$ alone; a field
    that holds $u$ only (steady, shear, a 1-component turbulence) gives $u_t = 0$. The
    rotor plane is taken as vertical (no tilt, no cone, as the structure). A non-finite
    wind is not raised here (it would end a whole batch): it makes the derivative
    non-finite, which ends that run with its cause
    (:func:`jaxrotor.system.explain_failure`).

    Args:
        system: the system.
        t: time, s.
        azimuth: rotor azimuth $\psi$, rad.
        out_of_plane: each section's downwind deflection $\delta_x$, m, shape (B, P), or
            None (the undeflected rotor).

    Returns:
        ``(psi, u, u_t)``: the blade azimuths $\psi_j$, rad, shape (B,), the wind normal
        to the rotor plane (downwind) and in its plane against the rotation, m/s, shape
        (B, P) each.
    """
    r = system.radius
    rotor = system.turbine.rotor
    psi = blade_azimuths(azimuth, system.n_blades)
    sin, cos = jnp.sin(psi)[:, None], jnp.cos(psi)[:, None]
    y = -r[None, :] * sin
    z = rotor.hub_height + r[None, :] * cos
    x = rotor.apex_x if out_of_plane is None else rotor.apex_x + out_of_plane
    u, v, w = system.wind.velocity_uvw(t, y, z, x=x)
    return psi, u, v * cos + w * sin


def hub_wind(system: RotorSystem | PreparedSystem, t) -> Float[Array, ""]:
    r"""The free wind's horizontal speed at the hub, $\sqrt{u^2 + v^2}$ at $(x, y, z) =
    (x_{apex}, 0, z_{hub})$, m/s: what OpenFAST's ServoDyn hands a controller
    (``HorWindV``, InflowWind's wind at the hub position, swap-array entry 27), for the
    baseline controller's wind-speed estimate (:mod:`jaxrotor.control._tracking`).

    Args:
        system: the system.
        t: time, s.
    """
    rotor = system.turbine.rotor
    u, v, _ = system.wind.velocity_uvw(t, jnp.zeros(()), jnp.asarray(rotor.hub_height, float), x=rotor.apex_x)
    return jnp.sqrt(u * u + v * v)


def _damping_power(system: PreparedSystem, qdot):
    """Power dissipated by the Rayleigh damping, ``sum_j qdot_j^T C qdot_j``, W."""
    if not system.structure.options.damping:
        return jnp.zeros(())
    return jnp.einsum("bk,bkl,bl->", qdot, system.structure.blades.damping, qdot)


def blade_pitch(system: RotorSystem | PreparedSystem, t, state: SystemState):
    """Each blade's pitch at a time: the schedule's, or with a closed-loop controller the
    actuated collective pitch of the state plus the schedule's blade offsets.

    Args:
        system: the system.
        t: time, s.
        state: the :class:`SystemState`.

    Returns:
        rad: a scalar (collective, no offsets) or shape (B,).

    Raises:
        InputError: a controller without its state (``SystemState.control`` None).
    """
    if system.controller is None:
        return system.pitch.blade_pitch(t)
    if state.control is None:
        raise check.InputError("evaluate: the closed-loop controller needs its state (SystemState.control), got "
                               "None: start from jaxrotor.system.initial_state")
    off = system.pitch.blade_offset
    return state.control.pitch if off is None else state.control.pitch + off


def torque_law(system: RotorSystem | PreparedSystem):
    """The generator torque law in force: the controller's, else the turbine's."""
    return system.turbine.controller if system.controller is None else system.controller.torque


# jitted so that a solve traces it once: diffrax traces the vector field 5-6 times (initial
# step, shapes, the step, the saved loads), and each later trace reuses the first's jaxpr
# (the WindPACT simulate lowers in 12 s instead of 20 s, and compiles about 15 % faster)
@eqx.filter_jit
def evaluate(system: RotorSystem | PreparedSystem, t: Float[Array, ""],
             state: SystemState) -> tuple[SystemState, Loads]:
    r"""Time derivative of the state and the loads at one time.

    The steps 1-5 of the module docstring (thesis Eqs. 2.26, 2.33-2.34, 3.31, 3.35):
    wind at the rotating sections, the blades' elastic velocities in the inflow (with
    ``coupling.fsi``), the BEMT or GDW section loads (with ``coupling.aerodynamics``),
    their projection on the blade coordinates, the generator torque (with
    ``coupling.generator``) and the accelerations. The energy integrals' rates are the
    power of the aerodynamic loads minus the generator's and the power
    dissipated by damping, $\dot q^T C \dot q$ summed over the blades.

    Args:
        system: the system (prepared once here if it is a :class:`RotorSystem`: prepare it
            yourself to evaluate it many times).
        t: time, s.
        state: the :class:`SystemState` at ``t``.

    Returns:
        ``(derivative, loads)``: $d(\text{state})/dt$ as a :class:`SystemState` (rad/s,
        rad/s^2, the blade coordinates' rates and accelerations, W for the two energy
        integrals, m/s^2 for the wake states) and the :class:`Loads` at ``t``.

    ??? cite "References"

        - D. Ju, "Modeling of a Wind Turbine Rotor-Blade System and its Applications",
          PhD thesis, University of Calgary, 2017, doi:10.11575/PRISM/26945.
    """
    s = prepare(system)
    nb, p = s.n_blades, s.radius.shape[0]
    turbine = s.turbine
    r = s.radius
    theta = blade_pitch(s, t, state)  # scalar, or (B,) with blade pitch offsets
    th = theta if theta.ndim == 0 else theta[:, None]  # against (B, P)
    omega = state.rotor_speed
    law = torque_law(s)

    # 1. wind at the rotating sections (FSI: at their deflected downwind position)
    def rotor_axes(coords):  # a blade motion at the sections on the rotor axes: (out of plane, in plane)
        flap = jnp.einsum("bpk,bk->bp", s.shape_flap, coords)
        edge = jnp.einsum("bpk,bk->bp", s.shape_edge, coords)
        return jnp.cos(th) * flap - jnp.sin(th) * edge, jnp.sin(th) * flap + jnp.cos(th) * edge

    psi, u, u_t = section_wind(s, t, state.azimuth, rotor_axes(state.q)[0] if s.coupling.fsi else None)

    # 2. blade elastic velocities at the sections (FSI)
    vx, vy = u, omega * jnp.broadcast_to(r, (nb, p)) + u_t
    if s.coupling.fsi:
        out_of_plane, in_plane = rotor_axes(state.qdot)
        vx = vx - out_of_plane
        vy = vy + in_plane

    # 3. aerodynamics (GDW: induced velocity from the wake states, thesis Fig. 2.5)
    inflow_rate = None if state.inflow is None else jnp.zeros_like(state.inflow)
    if s.coupling.aerodynamics and s.inflow_model == "gdw":
        out = gdw_section_loads(turbine, state.inflow, vx, vy, theta, psi, omega, wind_normal=jnp.mean(u),
                                mean_wind_speed=s.wind.mean_hub_speed(),
                                options=s.gdw_options, bem_options=s.bem_options, bem_solver=s.bem_solver,
                                section_mask=s.section_mask)
        sec, inflow_rate = out.sections, out.derivative
    elif s.coupling.aerodynamics:
        sec = solve_sections(turbine, vx, vy, theta, options=s.bem_options, solver=s.bem_solver)
    if s.coupling.aerodynamics:
        pn, pt = sec.normal_load, sec.tangential_load
        if s.section_mask is not None:  # a broken blade: no load beyond its tip
            pn, pt = pn * s.section_mask, pt * s.section_mask
        phi, alpha, a_ax, a_tan = sec.inflow_angle, sec.angle_of_attack, sec.axial_induction, sec.tangential_induction
    else:
        pn = pt = phi = alpha = a_ax = a_tan = jnp.zeros((nb, p))
    r_ends = load_radii(turbine, s.bem_options)
    px, py = loads_at_load_radii(pn, s.bem_options), loads_at_load_radii(pt, s.bem_options)
    c, sn = jnp.cos(th), jnp.sin(th)
    forces = jnp.einsum("bkp,bp->bk", s.load_flap, c * px + sn * py) + jnp.einsum(
        "bkp,bp->bk", s.load_edge, -sn * px + c * py
    )
    blade_torque = jnp.sum(s.load_torque * py, axis=-1)
    blade_thrust = jnp.trapezoid(px, r_ends, axis=-1)

    # 4. generator (the DC generator's two-way model: the current loop on the torque law)
    n_gear = turbine.drivetrain.gearbox_ratio
    w_gen = n_gear * omega
    dc = s.dc_generator
    two_way = dc is not None and dc.coupled
    if two_way and state.current_lag is None:
        raise check.InputError("evaluate: the two-way DC generator needs its current lag in the state "
                               "(SystemState.current_lag), got None: start from jaxrotor.system.initial_state")
    # torque_of(w, control): on the generator speed and the controller's states
    if s.controller is None:
        def torque_of(w, control):  # the generator's torque law (the fixed pitch does not enter)
            return generator_torque(law, w)
        control_rate = None
    else:  # the closed loop's: region 3's torque while the pitch is up (ROSCO's), constant power, TSR tracking
        def torque_of(w, control):  # (with a torque rate limit: the applied torque, a state)
            return loop_torque(s.controller, control, w)
    if s.coupling.generator:
        t_gen = torque_of(w_gen, state.control)
    else:
        t_gen = jnp.zeros_like(w_gen)

    def reference(w, control):  # the current loop's reference I_ref(w, control)
        return current_reference(dc, torque_of(w, control), w)

    current = voltage = lag_rate = None
    if two_way:
        i_ref = reference(w_gen, state.control)
        current = i_ref + state.current_lag
        current_deriv = current_rate(dc, current, i_ref)  # (I_ref - I) / tau
        t_gen = dc_generator_torque(dc, current, w_gen)
    torque_lss = n_gear * t_gen

    # 5. equations of motion
    acc_r, qdd = accelerations(
        s.structure, state.q, state.qdot, state.azimuth, omega, theta,
        blade_forces=forces, rotor_torque=jnp.sum(blade_torque) - torque_lss, mass_inverse=s.mass_inverse,
    )
    if s.controller is not None:  # (a rate-limited torque follows its command's rate: the acceleration)
        wind_hub = hub_wind(s, t) if needs_wind_estimate(s.controller) else None
        control_rate = controller_rates(s.controller, state.control, w_gen, wind_hub, n_gear * acc_r)
    aero_power = jnp.sum(blade_torque) * omega + jnp.sum(forces * state.qdot)
    gen_power = torque_lss * omega
    damp = _damping_power(s, state.qdot)
    if two_way:  # d(I - I_ref)/dt = dI/dt - dI_ref/dw dw/dt - dI_ref/dcontrol dcontrol/dt
        _, ref_rate = jax.jvp(reference, (w_gen, state.control), (n_gear * acc_r, control_rate))
        lag_rate = current_deriv - ref_rate
        voltage = terminal_voltage(dc, w_gen, current, current_deriv)
    elif state.current_lag is not None:
        lag_rate = jnp.zeros_like(state.current_lag)
    deriv = SystemState(
        azimuth=omega,
        rotor_speed=acc_r,
        q=state.qdot,
        qdot=qdd,
        work=aero_power - gen_power,
        dissipation=damp,
        inflow=inflow_rate,
        current_lag=lag_rate,
        control=control_rate,
    )
    if dc is not None and not two_way:  # one-way (thesis ch. 6.3): from the torque, speed and acceleration
        acc_gen = n_gear * acc_r
        _, torque_rate = jax.jvp(torque_of, (w_gen, state.control), (acc_gen, control_rate))
        out = dc_generator_outputs(dc, w_gen, acc_gen, t_gen, torque_rate)
        current, voltage = out.current, out.voltage
    oop, ip = tip_deflection(s.structure, state.q, theta)
    root_flap, root_edge = root_moments(s.structure, r_ends, px, py, theta, state.q, qdd, state.azimuth, omega, acc_r)
    loads = Loads(
        pitch=theta, wind=u, inflow_angle=phi, angle_of_attack=alpha, axial_induction=a_ax,
        tangential_induction=a_tan, normal_load=pn, tangential_load=pt, blade_torque=blade_torque,
        blade_thrust=blade_thrust, generator_speed=w_gen, generator_torque=t_gen, aero_power=aero_power,
        generator_power_shaft=gen_power, damping_power=damp, tip_oop=oop, tip_ip=ip,
        root_flap_moment=root_flap, root_edge_moment=root_edge,
        generator_current=current, generator_voltage=voltage,
    )
    return deriv, loads


def vector_field(t, state: SystemState, system: PreparedSystem) -> SystemState:
    r"""The diffrax vector field: the state's time derivative (:func:`evaluate`).

    Args:
        t: time, s.
        state: the :class:`SystemState`.
        system: the :class:`PreparedSystem` (diffrax's ``args``).

    Returns:
        $d(\text{state})/dt$ as a :class:`SystemState`.
    """
    return evaluate(system, t, state)[0]


def structural_field(t, state: SystemState, system: PreparedSystem) -> SystemState:
    """The structural part of the vector field.

    The rotor/blade equations with no aerodynamic or generator load (inertia, stiffness,
    damping, gravity, coupling). Cheap and stiff (the FEM's element modes): the implicit
    part of an IMEX split.

    Args:
        t: time, s.
        state: the :class:`SystemState`.
        system: the :class:`PreparedSystem`.

    Returns:
        The structural part of the state's time derivative.
    """
    s = prepare(system)
    theta = blade_pitch(s, t, state)
    acc_r, qdd = accelerations(s.structure, state.q, state.qdot, state.azimuth, state.rotor_speed, theta,
                               mass_inverse=s.mass_inverse)
    return SystemState(azimuth=state.rotor_speed, rotor_speed=acc_r, q=state.qdot, qdot=qdd,
                       work=jnp.zeros(()), dissipation=_damping_power(s, state.qdot),
                       inflow=None if state.inflow is None else jnp.zeros_like(state.inflow),
                       current_lag=None if state.current_lag is None else jnp.zeros_like(state.current_lag),
                       control=jax.tree_util.tree_map(jnp.zeros_like, state.control))


def load_field(t, state: SystemState, system: PreparedSystem) -> SystemState:
    """The load part of the vector field, ``vector_field - structural_field``.

    The accelerations caused by the aerodynamic and generator loads (affine in the loads,
    so the split is exact) and the rate of their work. Expensive (the BEM) and non-stiff:
    the explicit part of an IMEX split.

    Args:
        t: time, s.
        state: the :class:`SystemState`.
        system: the :class:`PreparedSystem`.

    Returns:
        The load part of the state's time derivative.
    """
    full = evaluate(system, t, state)[0]
    return jax.tree_util.tree_map(lambda a, b: a - b, full, structural_field(t, state, system))
