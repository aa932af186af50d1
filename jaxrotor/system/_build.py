"""One call from a turbine to a ready-to-integrate :class:`RotorSystem`."""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

from .. import _validate as check
from ..aero import AbstractInductionSolver, BEMOptions, GDWOptions, InflowAngleBracket
from ..control import BaselineController, DCGenerator, PitchOffset, PitchSchedule, with_pitch_offsets
from ..structure import (BrokenBlade, StructureOptions, assumed_mode_model, break_blade, break_radius, build_rotor_model,
                         modal_reduction)
from ..turbine import Turbine
from ..wind import AbstractWindField, SteadyWind
from ._rotor_system import BladeBreak, CouplingOptions, RotorSystem

STRUCTURAL_MODELS = ("reduced", "fem", "elastodyn")
"""The choices of ``build_system``'s ``structural_model`` (:func:`build_system`)."""


def build_system(
    turbine: Turbine,
    *,
    wind: AbstractWindField | float = 15.0,
    pitch: PitchSchedule | float = 0.2617993877991494,
    structural_model: str = "reduced",
    n_elements: int = 15,
    n_flap: int = 2,
    n_edge: int = 1,
    structure_options: StructureOptions = StructureOptions(),
    coupling: CouplingOptions = CouplingOptions(),
    bem_options: BEMOptions = BEMOptions(),
    faults=(),
    basis_rotor_speed: float | None = None,
    inflow_model: str = "bemt",
    gdw_options: GDWOptions = GDWOptions(),
    bem_solver: AbstractInductionSolver = InflowAngleBracket(),
    dc_generator: DCGenerator | None = None,
    controller: BaselineController | None = None,
) -> RotorSystem:
    """Build the coupled rotor-blade system.

    Args:
        turbine: the turbine (structural blade, drivetrain and controller required).
        wind: a wind field, or a steady uniform speed (m/s). Default 15 m/s.
        pitch: a :class:`jaxrotor.control.PitchSchedule` or a fixed pitch (rad). Default 15 deg.
        structural_model: ``"reduced"`` (default): Ritz reduction of the FEM to the first
            ``n_flap`` flap and ``n_edge`` edge modes of each blade (2 + 1 by default, the
            mode count of OpenFAST's ElastoDyn; see ``benchmarks/bench_simulate.py`` for the
            accuracy against the full FEM as the count grows); ``"fem"``: all
            4 ``n_elements`` nodal DOFs per blade (stiff: integrated by default with the
            Rosenbrock-W method); ``"elastodyn"``: OpenFAST ElastoDyn's blade model, the
            blade file's 2 flap + 1 edge polynomial mode shapes with their curvature along
            the twisted principal axes (:func:`jaxrotor.structure.assumed_mode_model`,
            ``twisted=True``), Ritz-projected on the FEM with ElastoDyn's midpoint sampling
            of the blade properties, each mode damped by its own ratio of the deck
            (ElastoDyn's rule, :func:`jaxrotor.structure.elastodyn_damping`).
        n_elements: FEM elements per blade (thesis: 15).
        n_flap: flap modes per blade of the ``"reduced"`` model, >= 0.
        n_edge: edge modes per blade of the ``"reduced"`` model, >= 0 (with ``n_flap``
            at least one).
        structure_options: the structural switches (gravity, centrifugal stiffening,
            rotor-elastic coupling, ...).
        coupling: FSI, aerodynamics, generator switches (:class:`CouplingOptions`).
        bem_options: BEM corrections.
        faults: blade faults (:class:`jaxrotor.structure.IceAccretion`,
            :class:`~jaxrotor.structure.StiffnessLoss`,
            :class:`~jaxrotor.structure.BilinearCrack`,
            :class:`~jaxrotor.structure.PointMass`: in the structural model;
            :class:`jaxrotor.control.PitchOffset`: added to the pitch schedule's
            ``blade_offset``; at most one :class:`~jaxrotor.structure.BrokenBlade`, which
            happens during the run: the other faults are present from the start and stay
            on the broken blade's kept part).
        basis_rotor_speed: rotor speed (rad/s) at which the reduction's mode shapes are
            computed; default the rated rotor speed. The rotor-speed dependence itself is
            kept exactly in the reduced operators.
        inflow_model: ``"bemt"`` (default) or ``"gdw"`` (generalized dynamic wake, thesis
            ch. 2.2).
        gdw_options: the GDW switches (:class:`jaxrotor.aero.GDWOptions`).
        bem_solver: the induction solver (:class:`jaxrotor.InflowAngleBracket`, default,
            :class:`jaxrotor.InflowAngleTable`, the same root at less than half the cost of
            an evaluation, built once per solve unless built already, e.g. by
            :func:`jaxrotor.aero.inflow_angle_table`, which a :class:`jaxrotor.system.Case`
            uses, or :class:`jaxrotor.FixedPointInduction`).
        dc_generator: a DC generator model (:class:`jaxrotor.control.DCGenerator`; e.g.
            ``DCGenerator.rated(turbine.controller)``), or None (the torque law alone).
        controller: a closed-loop :class:`jaxrotor.control.BaselineController` (e.g. from
            :func:`jaxrotor.system.tune_baseline_controller`): ``pitch`` is then the initial
            pitch; None (default): open loop.

    Returns:
        A :class:`RotorSystem` (primary inputs only: the derived arrays are computed when it
        is integrated, :func:`jaxrotor.system.prepare`).

    Raises:
        InputError: an unknown model, a bad mode count, a turbine without structural blade,
            drivetrain or (with the generator on) controller, a non-finite structural model.
    """
    check.one_of("build_system.structural_model", structural_model, STRUCTURAL_MODELS)
    if not isinstance(wind, AbstractWindField):
        wind = SteadyWind(wind)
    if not isinstance(pitch, PitchSchedule):
        pitch = PitchSchedule.constant(pitch)
    faults = tuple(faults)
    pitch = with_pitch_offsets(pitch, faults, turbine.rotor.n_blades)
    faults = tuple(f for f in faults if not isinstance(f, PitchOffset))
    # ElastoDyn samples the blade properties at its element midpoints (its blade mass,
    # 3912.59 kg, is exactly that of the midpoint-sampled elements)
    sampling = "midpoint" if structural_model == "elastodyn" else "mean"
    breaks = [f for f in faults if isinstance(f, BrokenBlade)]
    if len(breaks) > 1:
        raise check.InputError(f"build_system.faults: one blade break per run, got {len(breaks)}")
    faults = tuple(f for f in faults if not isinstance(f, BrokenBlade))
    model = build_rotor_model(turbine, n_elements, structure_options, faults=faults, sampling=sampling)
    fem = model
    if structural_model == "elastodyn":
        model = assumed_mode_model(model, turbine.structural_blade, ("flap1", "flap2", "edge1"), twisted=True,
                                   damping="elastodyn")
    if structural_model == "reduced":
        for name, n in (("n_flap", n_flap), ("n_edge", n_edge)):
            if not isinstance(n, int) or n < 0:
                raise check.InputError(f"build_system.{name}: must be an integer >= 0, got {n!r}")
        if n_flap + n_edge < 1:
            raise check.InputError("build_system: keep at least one mode (n_flap + n_edge >= 1)")
        if basis_rotor_speed is None:
            basis_rotor_speed = (
                turbine.controller.rated_generator_speed / turbine.drivetrain.gearbox_ratio
                if turbine.controller is not None and turbine.drivetrain is not None
                else 0.0
            )
        model = modal_reduction(model, n_flap=n_flap, n_edge=n_edge, rotor_speed=jnp.asarray(basis_rotor_speed),
                                pitch=pitch(0.0))
    blade_break = None
    if breaks:
        brk = breaks[0]
        # the broken blade's modes: the reduced model's count (ElastoDyn's 2 flap + 1 edge);
        # the full FEM keeps its nodal DOFs
        counts = {"reduced": (n_flap, n_edge), "elastodyn": (2, 1)}.get(structural_model, (None, None))
        speed = basis_rotor_speed if basis_rotor_speed is not None else 0.0
        after, state_map = break_blade(fem, model, brk, *counts, rotor_speed=jnp.asarray(float(speed)),
                                       pitch=pitch(brk.time))
        blade_break = BladeBreak(fault=brk, structure=after, state_map=state_map, tip_radius=break_radius(fem, brk))
    bad = check.first_non_finite(model)
    if bad is not None:
        sb = turbine.structural_blade
        largest = ", ".join(f"{n} up to {float(np.max(np.abs(np.asarray(getattr(sb, n))))):.3g}"
                            for n in ("mass_density", "flap_stiffness", "edge_stiffness"))
        raise check.InputError(f"build_system: the structural model is not finite ({bad[0]} = {bad[1]!r}): the "
                               f"blade data overflow in float64 ({largest})")
    return RotorSystem(turbine, model, wind, pitch, coupling=coupling, bem_options=bem_options, bem_solver=bem_solver,
                       inflow_model=inflow_model, gdw_options=gdw_options, structural_model=structural_model,
                       blade_break=blade_break, dc_generator=dc_generator, controller=controller)
