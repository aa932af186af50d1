"""The ``jaxrotor`` command line.

Sub-commands (``jaxrotor <command> --help`` for the flags):

* ``bem``: steady BEM at one operating point (table or ``--json``).
* ``cp-surface``: Cp/Ct/Cq over a TSR x pitch grid: CSV or netCDF, a PNG contour plot
  and optionally ROSCO's ``Cp_Ct_Cq.txt``.

Angles and rotor speeds are in degrees and rpm here, at the edge; the API uses radians
and rad/s.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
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
    p.add_argument("--no-drag-in-induction", action="store_true", help="leave Cd out of the induction (CCBlade usecd=False)")


def _options(args):
    from .aero import BEMOptions

    return BEMOptions(drag_in_induction=not args.no_drag_in_induction)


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


def build_parser() -> argparse.ArgumentParser:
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
    return parser


def main(argv: list[str] | None = None) -> int:
    from ._validate import InputError

    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except InputError as err:
        print(f"jaxrotor: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
