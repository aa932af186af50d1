"""The ``jaxrotor`` command line.

Sub-commands (``jaxrotor <command> --help`` for the flags):

* ``bem``: steady BEM at one operating point (table or ``--json``).
* ``cp-surface``: Cp/Ct/Cq over a TSR x pitch grid: CSV or netCDF, a PNG contour plot
  and optionally ROSCO's ``Cp_Ct_Cq.txt``.
* ``modes``: blade flap/edge natural frequencies at a rotor speed (``--json``).
* ``simulate``: the coupled aeroelastic time simulation (the main job): netCDF, PNG,
  summary table or ``--json``.

Angles and rotor speeds are in degrees and rpm here, at the edge; the API uses radians
and rad/s.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import warnings
from pathlib import Path

import numpy as np


def _turbine(args):
    from .turbine import load_openfast, windpact15

    if args.fst:
        return load_openfast(args.fst, polar_smoothing=args.polars)
    return windpact15(args.polars)


def _solver(name):
    from .aero import FixedPointInduction, InflowAngleBracket

    return {"bracket": InflowAngleBracket(), "fixed-point": FixedPointInduction()}[name]


def _add_turbine_flags(p):
    p.add_argument("--fst", help="OpenFAST .fst deck to load instead of the bundled WindPACT 1.5 MW")
    p.add_argument("--polars", choices=("linear", "ccblade"), default="linear",
                   help="polar interpolation: linear as AeroDyn (default) or CCBlade's smoothing splines")
    p.add_argument("--solver", choices=("bracket", "fixed-point"), default="bracket",
                   help="induction solver: bracketed inflow-angle residual (default) or the thesis' fixed point")
    _add_bem_flags(p)


def _add_bem_flags(p):
    p.add_argument("--no-drag-in-induction", action="store_true",
                   help="leave Cd out of the induction (CCBlade usecd=False, AeroDyn AIDrag/TIDrag=False)")
    p.add_argument("--end-nodes", choices=("ccblade", "aerodyn"),
                   help="blade nodes on the hub/tip radius: moved 1 %% inward (ccblade, default) or kept with "
                        "AeroDyn's fixed induction a = 1 (aerodyn: reproduces OpenFAST)")


def _options(args):
    from .aero import BEMOptions

    return BEMOptions(drag_in_induction=not args.no_drag_in_induction, end_nodes=args.end_nodes or "ccblade")


def _grid(text: str, name: str) -> np.ndarray:
    """``start:stop:count`` or a comma list."""
    try:
        if ":" in text:
            a, b, n = text.split(":")
            return np.linspace(float(a), float(b), int(n))
        return np.array([float(x) for x in text.split(",")])
    except ValueError:
        raise SystemExit(f"jaxrotor: --{name} must be start:stop:count or a comma list, got {text!r}") from None


def cmd_bem(args) -> int:
    """``jaxrotor bem``: steady BEM at one operating point."""
    import jax

    from .aero import rotor_performance
    from .turbine import OperatingPoint

    turbine = _turbine(args)
    op = OperatingPoint.from_rpm_deg(args.wind, args.rpm, args.pitch)
    perf = jax.jit(lambda t, o: rotor_performance(t, o, options=_options(args), solver=_solver(args.solver)))(turbine, op)
    sec = perf.sections
    out = {
        "turbine": turbine.name,
        "wind_m_s": args.wind,
        "rotor_speed_rpm": args.rpm,
        "pitch_deg": args.pitch,
        "power_W": float(perf.power),
        "thrust_N": float(perf.thrust),
        "torque_Nm": float(perf.torque),
        "cp": float(perf.cp),
        "ct": float(perf.ct),
        "cq": float(perf.cq),
        "tsr": float(perf.tsr),
        "converged": bool(perf.converged),
    }
    if args.json:
        if args.sections:
            out["sections"] = {
                "radius_m": np.asarray(sec.radius).tolist(),
                "axial_induction": np.asarray(sec.axial_induction).tolist(),
                "tangential_induction": np.asarray(sec.tangential_induction).tolist(),
                "inflow_angle_deg": np.degrees(np.asarray(sec.inflow_angle)).tolist(),
                "angle_of_attack_deg": np.degrees(np.asarray(sec.angle_of_attack)).tolist(),
                "cl": np.asarray(sec.cl).tolist(),
                "cd": np.asarray(sec.cd).tolist(),
                "normal_load_N_m": np.asarray(sec.normal_load).tolist(),
                "tangential_load_N_m": np.asarray(sec.tangential_load).tolist(),
            }
        print(json.dumps(out))
        return 0
    print(f"{turbine.name}: steady BEM ({args.solver}, polars {args.polars})")
    print(f"  wind {args.wind:g} m/s, rotor {args.rpm:g} rpm, pitch {args.pitch:g} deg")
    rows = [
        ("power", out["power_W"] / 1e3, "kW"),
        ("thrust", out["thrust_N"] / 1e3, "kN"),
        ("torque", out["torque_Nm"] / 1e3, "kN m"),
        ("Cp", out["cp"], "-"),
        ("Ct", out["ct"], "-"),
        ("Cq", out["cq"], "-"),
        ("TSR", out["tsr"], "-"),
    ]
    for name, value, unit in rows:
        print(f"  {name:<8}{value:>14.6g}  {unit}")
    print(f"  converged: {out['converged']}")
    if args.sections:
        print(f"\n  {'r (m)':>8} {'a':>9} {'a_t':>9} {'phi':>8} {'alpha':>8} {'Cl':>8} {'Cd':>8} {'Fn (N/m)':>10} {'Ft (N/m)':>10}")
        for k in range(sec.radius.shape[0]):
            print(f"  {float(sec.radius[k]):8.3f} {float(sec.axial_induction[k]):9.5f} "
                  f"{float(sec.tangential_induction[k]):9.5f} {np.degrees(float(sec.inflow_angle[k])):8.3f} "
                  f"{np.degrees(float(sec.angle_of_attack[k])):8.3f} {float(sec.cl[k]):8.4f} {float(sec.cd[k]):8.4f} "
                  f"{float(sec.normal_load[k]):10.2f} {float(sec.tangential_load[k]):10.2f}")
    return 0


def cmd_cp_surface(args) -> int:
    """``jaxrotor cp-surface``: the Cp/Ct/Cq surface, its files and plot."""
    import jax

    from .aero import cp_surface, optimum_cp
    from .io import surface_to_dataset, write_rosco_performance, write_surface_csv
    from .plots import plot_cp_surface

    turbine = _turbine(args)
    tsr = _grid(args.tsr, "tsr")
    pitch = np.radians(_grid(args.pitch, "pitch"))
    t0 = time.perf_counter()
    surf = jax.jit(
        lambda t, x, p: cp_surface(t, x, p, wind_speed=args.wind, options=_options(args), solver=_solver(args.solver))
    )(turbine, tsr, pitch)
    surf.cp.block_until_ready()
    wall = time.perf_counter() - t0
    best = optimum_cp(turbine, surf, refine=not args.no_refine, options=_options(args), solver=_solver(args.solver))
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    files = []
    if args.format == "csv":
        files.append(write_surface_csv(surf, out.with_suffix(".csv")))
    else:
        path = out.with_suffix(".nc")
        surface_to_dataset(surf, turbine.name).to_netcdf(path, engine="scipy")
        files.append(path)
    files.append(plot_cp_surface(surf, out.with_suffix(".png"), title=f"{turbine.name}: power coefficient"))
    if args.rosco:
        files.append(write_rosco_performance(surf, out.parent / "Cp_Ct_Cq.txt", turbine.name))
    n_bad = int(np.size(surf.converged) - np.count_nonzero(np.asarray(surf.converged)))
    print(f"{turbine.name}: Cp surface {tsr.size} TSR x {pitch.size} pitch in {wall:.2f} s (incl. compile), "
          f"{n_bad} unconverged points")
    print(f"  Cp max {float(best.cp):.5f} at TSR {float(best.tsr):.3f}, pitch {np.degrees(float(best.pitch)):.3f} deg "
          f"(Ct {float(best.ct):.3f})")
    for f in files:
        print(f"  wrote {f}")
    return 0


def cmd_modes(args) -> int:
    """``jaxrotor modes``: rotating-blade flap and edge frequencies (and a Campbell PNG)."""
    from .structure import StructureOptions, blade_modes_summary

    turbine = _turbine(args)
    opts = StructureOptions.thesis() if args.thesis else StructureOptions()
    out = blade_modes_summary(turbine, args.rpm, pitch=np.radians(args.pitch), n_modes=args.modes,
                              n_elements=args.elements, options=opts,
                              sampling="midpoint" if args.thesis else "mean")
    out["classification"] = "each mode is called flap or edge by its dominant share of modal kinetic energy"
    if args.campbell:
        from .structure import build_rotor_model, campbell, plot_campbell

        model = build_rotor_model(turbine, args.elements, opts, sampling="midpoint" if args.thesis else "mean")
        speeds = np.linspace(0.0, max(1.5 * args.rpm, 1.0), 50) * np.pi / 30.0
        data = campbell(model, speeds, pitch=np.radians(args.pitch), n_modes=args.modes)
        out["campbell_png"] = str(plot_campbell(data, args.campbell, title=f"{turbine.name}: Campbell diagram"))
    if args.json:
        print(json.dumps(out))
        return 0
    print(f"{turbine.name}: blade natural frequencies at {args.rpm:g} rpm, pitch {args.pitch:g} deg "
          f"({args.elements} elements, gravity off)")
    for i, (f, e) in enumerate(zip(out["flap_hz"], out["edge_hz"]), 1):
        print(f"  mode {i}: flap {f:8.4f} Hz   edge {e:8.4f} Hz")
    print("  (mixed modes are classified by their dominant direction)")
    if args.campbell:
        print(f"  wrote {out['campbell_png']}")
    return 0


def _numbers(text: str, n: int, name: str) -> tuple:
    try:
        v = tuple(float(x) for x in text.split(":"))
    except ValueError:
        v = ()
    if len(v) != n:
        raise SystemExit(f"jaxrotor: --{name} needs {n} numbers separated by ':', got {text!r}")
    return v


def _case_from_args(args):
    import dataclasses

    from .system.case import Case, read_case

    case = read_case(args.case) if args.case else Case()
    over = {}
    for flag, field in (("wind", "wind"), ("pitch", "pitch"), ("rpm", "rpm"), ("tmax", "t_final"),
                        ("dt_save", "dt_save"), ("model", "structural_model"), ("n_elements", "n_elements"),
                        ("n_flap", "n_flap"), ("n_edge", "n_edge"), ("solver", "solver"), ("rtol", "rtol"),
                        ("atol", "atol"), ("max_steps", "max_steps"), ("shear", "shear_exponent"), ("bts", "bts"),
                        ("turbulence_seed", "turbulence_seed"), ("ti", "turbulence_intensity"), ("out", "output"),
                        ("inflow", "inflow"), ("end_nodes", "end_nodes")):
        v = getattr(args, flag)
        if v is not None:
            over[field] = v
    if args.wind_step:
        over["wind_step"] = _numbers(args.wind_step, 3, "wind-step")
    if args.wind_ramp:
        over["wind_ramp"] = _numbers(args.wind_ramp, 4, "wind-ramp")
    if args.pitch_step:
        over["pitch_step"] = _numbers(args.pitch_step, 3, "pitch-step")
    for flag, field in (("no_gravity", "gravity"), ("no_centrifugal", "centrifugal_stiffening"),
                        ("no_coupling", "rotor_coupling"), ("no_fsi", "fsi"), ("no_drag_in_induction", "drag_in_induction")):
        if getattr(args, flag):
            over[field] = False
    faults = list(case.faults)
    for text in args.ice or []:
        b, e, f = _numbers(text, 3, "ice")
        faults.append({"kind": "ice", "blade": int(b), "element": int(e), "factor": f})
    over["faults"] = tuple(faults)
    return dataclasses.replace(case, **over).validate()


def cmd_simulate(args) -> int:
    """``jaxrotor simulate``: the coupled time simulation (the main job)."""
    import jax

    from .errors import ValidityWarning
    from .system import simulate, summary, to_dataset, write_netcdf
    from .system.case import system_from_case
    from .plots import plot_simulation

    case = _case_from_args(args)
    turbine = _turbine(args)
    t_start = time.perf_counter()
    system, y0, solver = system_from_case(case, turbine)
    if not args.json:
        print(f"{turbine.name}: {case.t_final:g} s, {case.structural_model} structure "
              f"({system.n_dof} DOF per blade), wind {case.wind:g} m/s, pitch {case.pitch:g} deg")
    sim = simulate(system, case.t_final, y0, dt_save=case.dt_save, solver=solver, rtol=case.rtol, atol=case.atol,
                   max_steps=case.max_steps, progress=not args.json and not args.no_progress)
    jax.block_until_ready(sim.states.rotor_speed)
    wall = time.perf_counter() - t_start
    with warnings.catch_warnings():  # the validity notes are printed with the summary instead
        warnings.simplefilter("ignore", ValidityWarning)
        ds = to_dataset(system, sim, attrs={k: v for k, v in vars(case).items() if isinstance(v, (int, float, str))})
    out = Path(case.output)
    nc = write_netcdf(ds, out.with_suffix(".nc"))
    png = None if args.no_plot else plot_simulation(ds, out.with_suffix(".png"), title=f"{turbine.name}")
    stats = summary(ds, window_s=min(30.0, case.t_final / 2))
    stats.update({"wall_s": wall, "num_steps": int(sim.stats["num_steps"]), "output": str(nc),
                  "plot": str(png) if png else None})
    if args.json:
        print(json.dumps(stats))
        return 0
    t_a, t_b = stats["window_s"]
    print(f"\n  statistics over t = {t_a:g}-{t_b:g} s (blade 1 deflections):")
    rows = [("rotor speed mean", stats["rotor_speed_rpm_mean"], "rpm"),
            ("OoP tip deflection mean", stats["oop_tip_defl_m_mean"], "m"),
            ("OoP tip deflection p2p", stats["oop_tip_defl_m_p2p"], "m"),
            ("IP tip deflection mean", stats["ip_tip_defl_m_mean"], "m"),
            ("IP tip deflection p2p", stats["ip_tip_defl_m_p2p"], "m"),
            ("rotor torque mean", stats["rot_torque_Nm_mean"] / 1e3, "kN m"),
            ("rotor thrust mean", stats["rot_thrust_N_mean"] / 1e3, "kN"),
            ("generator power mean", stats["gen_power_W_mean"] / 1e3, "kW")]
    for name, value, unit in rows:
        print(f"  {name:<26}{value:>12.5g}  {unit}")
    for note in stats["validity_warnings"]:
        print(f"  warning: {note}")
    print(f"  wall time {wall:.1f} s (incl. compile), {stats['num_steps']} solver steps")
    print(f"  wrote {nc}" + (f" and {png}" if png else ""))
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every sub-command."""
    parser = argparse.ArgumentParser(prog="jaxrotor", description="Differentiable aeroelastic rotor-blade solver (JAX)")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("bem", help="steady BEM at one operating point")
    _add_turbine_flags(p)
    p.add_argument("--wind", type=float, default=10.0, help="wind speed, m/s (default 10)")
    p.add_argument("--rpm", type=float, default=13.44, help="rotor speed, rpm (default 13.44)")
    p.add_argument("--pitch", type=float, default=15.0, help="blade pitch, deg (default 15)")
    p.add_argument("--sections", action="store_true", help="also print the per-section solution")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_bem)

    p = sub.add_parser("cp-surface", help="Cp/Ct/Cq surface over TSR x pitch")
    _add_turbine_flags(p)
    p.add_argument("--tsr", default="2:14:50", help="TSR grid, start:stop:count or list (default 2:14:50)")
    p.add_argument("--pitch", default="-2:30:50", help="pitch grid, deg (default -2:30:50)")
    p.add_argument("--wind", type=float, default=10.0, help="wind speed, m/s (scale only; default 10)")
    p.add_argument("--out", default="out/cp_surface", help="output path stem (default out/cp_surface)")
    p.add_argument("--format", choices=("csv", "netcdf"), default="csv", help="table format (default csv)")
    p.add_argument("--rosco", action="store_true", help="also write ROSCO's Cp_Ct_Cq.txt next to the output")
    p.add_argument("--no-refine", action="store_true", help="report the best grid point without gradient refinement")
    p.set_defaults(func=cmd_cp_surface)

    p = sub.add_parser("modes", help="blade natural frequencies (flap, edge) at a rotor speed")
    _add_turbine_flags(p)
    p.add_argument("--rpm", type=float, default=20.3, help="rotor speed, rpm (default 20.3)")
    p.add_argument("--pitch", type=float, default=0.0, help="blade pitch, deg (default 0)")
    p.add_argument("--modes", type=int, default=3, help="flap and edge modes to print (default 3)")
    p.add_argument("--elements", type=int, default=15, help="finite elements per blade (default 15)")
    p.add_argument("--thesis", action="store_true", help="thesis model: midpoint properties, no in-plane softening")
    p.add_argument("--campbell", metavar="PNG", help="also write a Campbell diagram (0 to 1.5 x rpm, 1P/3P/6P lines)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_modes)

    from .system.build import STRUCTURAL_MODELS
    from .system.case import SOLVERS

    p = sub.add_parser("simulate", help="coupled aeroelastic time simulation (the main job)")
    p.add_argument("--fst", help="OpenFAST .fst deck to load instead of the bundled WindPACT 1.5 MW")
    p.add_argument("--polars", choices=("linear", "ccblade"), default="linear", help="polar interpolation")
    p.add_argument("--case", help="TOML case file (flags override it)")
    p.add_argument("--wind", type=float, help="steady wind speed, m/s (default 15)")
    p.add_argument("--pitch", type=float, help="blade pitch, deg (default 15)")
    p.add_argument("--rpm", type=float, help="initial rotor speed, rpm (default 10)")
    p.add_argument("--tmax", type=float, help="simulated time, s (default 150)")
    p.add_argument("--dt-save", type=float, help="output interval, s (default 0.05)")
    p.add_argument("--model", choices=STRUCTURAL_MODELS,
                   help="structural model: reduced (FEM modes, default), fem (full FEM) or elastodyn "
                        "(ElastoDyn's 2 flap + 1 edge twisted polynomial mode shapes)")
    p.add_argument("--n-elements", type=int, help="FEM elements per blade (default 15)")
    p.add_argument("--n-flap", type=int, help="flap modes per blade, reduced model (default 2)")
    p.add_argument("--n-edge", type=int, help="edge modes per blade, reduced model (default 1)")
    p.add_argument("--solver", choices=SOLVERS,
                   help="ODE solver (default auto: Tsit5 for the reduced model, the Rosenbrock-W method "
                        "ROS34PW2 with the structural Jacobian for the FEM)")
    p.add_argument("--rtol", type=float, help="relative tolerance (default 1e-3)")
    p.add_argument("--atol", type=float, help="absolute tolerance (default 1e-4)")
    p.add_argument("--max-steps", type=int, help="solver step limit (default 400000)")
    p.add_argument("--shear", type=float, help="power-law shear exponent 0..1 (default 0)")
    p.add_argument("--wind-step", help="wind step t:before:after (s, m/s, m/s)")
    p.add_argument("--wind-ramp", help="wind ramp t0:t1:before:after")
    p.add_argument("--pitch-step", help="pitch step t:before:after (s, deg, deg)")
    p.add_argument("--bts", help="TurbSim .bts full-field wind file")
    p.add_argument("--turbulence-seed", type=int, help="built-in Kaimal/IEC turbulence with this seed")
    p.add_argument("--ti", type=float, help="turbulence intensity for --turbulence-seed (default IEC class A)")
    p.add_argument("--ice", action="append", help="ice: blade:element:mass_factor (1-based), repeatable")
    p.add_argument("--no-gravity", action="store_true", help="switch gravity off")
    p.add_argument("--no-centrifugal", action="store_true", help="switch centrifugal stiffening off")
    p.add_argument("--no-coupling", action="store_true", help="switch the rotor-elastic coupling terms off")
    p.add_argument("--no-fsi", action="store_true", help="leave the blade velocities out of the inflow")
    p.add_argument("--inflow", choices=("bemt", "gdw"),
                   help="inflow model: steady BEMT or generalized dynamic wake (default bemt)")
    _add_bem_flags(p)
    p.add_argument("--out", help="output path stem (default out/simulate)")
    p.add_argument("--no-plot", action="store_true", help="skip the PNG")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true", help="print one JSON summary object")
    p.set_defaults(func=cmd_simulate)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point; an ``InputError`` prints one line and returns 2."""
    from ._validate import InputError

    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except InputError as err:
        print(f"jaxrotor: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
