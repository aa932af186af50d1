"""Where the closed-loop flap DEL gap sits: ``RootMyb1`` split into its parts in both codes.

    python benchmarks/openfast_root_moment_parts.py --deck DIR/deck_uvw --openfast PATH [--at 203.45]

``DIR`` is the work folder of ``bench_openfast_turbulence.py --rosco --tmax 600`` (its deck,
``.bts`` and ``DISCON.IN``). The deck is copied to ``DIR/deck_uvw_nodal`` with AeroDyn's and
ElastoDyn's all-node outputs switched on (``Fx``, ``Fy``; ``TDx``, ``TDz``) and run again;
jaxrotor runs the same case (``structural_model="elastodyn"``, the comparison's set-up). For
blade 1, over the record and at the ``--at`` extreme (the largest ``RootMyb1`` within 1.5 s):

- aerodynamic part $\\int x\\,(\\cos\\theta\\, F_x + \\sin\\theta\\, F_y)\\,dx$ on AeroDyn's
  nodes (trapezoidal, the same rule for both codes);
- centrifugal relief $-\\Omega^2 \\int \\rho\\, r\\, u_x\\, dx$: OpenFAST's from its nodal
  flap deflections ``TDx`` (and ``TDz``) and the blade file's mass, jaxrotor's from its
  operators (:func:`jaxrotor.structure.root_moments`);
- gravity: $g \\sin\\psi \\sin\\theta\\, S_x + g \\cos\\psi \\int \\rho\\, u_x\\, dx$;
- inertial (d'Alembert) part: jaxrotor's $-\\int x \\rho\\, \\ddot u\\, dx$ from its modal
  accelerations, OpenFAST's the rest of its ``RootMyb1``;

and the transfer from the aerodynamic to the inertial part per frequency
($|P_{AI}| / P_{AA}$, Welch), which shows how strongly each code's blade amplifies the
aerodynamic load near its first flap mode.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import re
import shutil
import subprocess
import sys

import numpy as np
from scipy.signal import csd, welch

import jaxrotor as jr
from jaxrotor import system as sy

HERE = os.path.dirname(__file__)
_spec = importlib.util.spec_from_file_location("bench_openfast_turbulence",
                                               os.path.join(HERE, "bench_openfast_turbulence.py"))
bot = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bot)


def _nodal_outlist(path: str, names: list[str]) -> None:
    """Put ``names`` into the optional all-node output list of an AeroDyn or ElastoDyn file."""
    text = open(path).read()
    head = re.search(r"(BldNd_BlOutNd.*\n.*OutList.*\n)", text)
    if head is None:
        sys.exit(f"{path}: no all-node output section (BldNd_BlOutNd)")
    end = text.index("END", head.end())
    text = text[:head.end()] + "".join(f'"{n}"\n' for n in names) + text[end:]
    open(path, "w").write(text)


def _trapz_moment(x, fx, fy, pitch):
    return np.trapezoid(x * (np.cos(pitch)[:, None] * fx + np.sin(pitch)[:, None] * fy), x, axis=1)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--deck", required=True, help="bench_openfast_turbulence.py's deck_uvw folder (--rosco)")
    ap.add_argument("--openfast", default=shutil.which("openfast"))
    ap.add_argument("--at", type=float, default=203.45, help="time near the extreme to split, s")
    ap.add_argument("--tmax", type=float, default=600.0)
    args = ap.parse_args()
    if not args.openfast or not os.path.exists(args.openfast):
        sys.exit("openfast_root_moment_parts.py: --openfast: no OpenFAST executable (see README, Benchmarks)")
    work = os.path.dirname(os.path.abspath(args.deck))
    nodal = args.deck.rstrip("/") + "_nodal"
    shutil.copytree(args.deck, nodal, dirs_exist_ok=True)
    case_dir = os.path.join(nodal, "WP_VSP_WTurb")
    _nodal_outlist(os.path.join(case_dir, "WP_Baseline_AeroDyn15.dat"), ["Fx", "Fy"])
    _nodal_outlist(os.path.join(case_dir, "WP_VSP_WTurb_ElastoDyn.dat"), ["TDx", "TDz"])
    print(f"OpenFAST on {case_dir} (all-node outputs) ...", flush=True)
    with open(os.path.join(case_dir, "openfast.log"), "w") as log:
        if subprocess.run([args.openfast, "WP_VSP_WTurb.fst"], cwd=case_dir, stdout=log,
                          stderr=subprocess.STDOUT).returncode:
            sys.exit(f"OpenFAST failed: {case_dir}/openfast.log")
    of = bot.read_out(os.path.join(case_dir, "WP_VSP_WTurb.out"))

    turbine = jr.windpact15()
    _, discon, pitch, rpm = bot.rosco_discon(turbine, work, wind=15.0)
    case = sy.Case(bts=os.path.join(work, "wind_uvw.bts"), pitch=pitch, rpm=rpm, t_final=args.tmax,
                   structural_model="elastodyn", end_nodes="aerodyn", drag_in_induction=False, rotor_coupling=False,
                   controller="baseline", discon=discon)
    print("jaxrotor on the same .bts ...", flush=True)
    system, y0, solver = sy.system_from_case(case, turbine)
    sim = sy.simulate(system, args.tmax, y0, solver=solver)
    t = np.asarray(sim.ts)
    ld, st = sim.loads, sim.states
    model = system.structure
    ops = model.blade(0)
    rh = float(turbine.rotor.hub_radius)
    q, qdot = np.asarray(st.q)[:, 0], np.asarray(st.qdot)[:, 0]
    qdd = np.gradient(qdot, t, axis=0)
    omega = np.asarray(st.rotor_speed)
    lever = np.asarray(ops.shape_first_f - rh * ops.shape_mass_f)
    parts_jx = {"inertial": -(qdd @ lever), "centrifugal": -(omega**2) * (q @ np.asarray(ops.shape_first_f))}
    radius = np.asarray(system.radius)
    x = radius - radius[0]
    pitch_jx = np.asarray(ld.pitch).reshape(len(t), -1)[:, 0]
    parts_jx["aero"] = _trapz_moment(x, np.asarray(ld.normal_load)[:, 0], np.asarray(ld.tangential_load)[:, 0],
                                     pitch_jx)
    myb_jx = np.asarray(ld.root_flap_moment)[:, 0]

    # OpenFAST's parts on its own output times (the same 0.05 s grid)
    n_ad = len(radius)
    th = np.radians(of["BldPitch1"])
    fx = np.stack([of[f"AB1N{k + 1:03d}Fx"] for k in range(n_ad)], 1)
    fy = np.stack([of[f"AB1N{k + 1:03d}Fy"] for k in range(n_ad)], 1)
    n_ed = sum(1 for k in of if re.fullmatch(r"B1N\d{3}TDx", k))
    L = float(radius[-1] - rh)
    nodes = (np.arange(n_ed) + 0.5) / n_ed * L  # ElastoDyn's equal elements, outputs at their midpoints
    sb = turbine.structural_blade
    rho = np.interp(nodes, np.asarray(sb.span_fraction) * L, np.asarray(sb.mass_density))
    tdx = np.stack([of[f"B1N{k + 1:03d}TDx"] for k in range(n_ed)], 1)
    tdz = np.stack([of[f"B1N{k + 1:03d}TDz"] for k in range(n_ed)], 1)
    w2 = (of["RotSpeed"] * np.pi / 30.0) ** 2
    s_x = float(ops.first_moment - rh * ops.blade_mass)
    g = float(model.gravity)
    psi = np.radians(of["Azimuth"])
    parts_of = {"aero": _trapz_moment(x, fx, fy, th),
                "centrifugal": -w2 * np.sum(rho * (rh + nodes + tdz) * tdx, 1) * (L / n_ed)}
    gravity_of = g * np.sin(psi) * np.sin(th) * s_x + g * np.cos(psi) * np.sum(rho * tdx, 1) * (L / n_ed)
    parts_of["inertial"] = of["RootMyb1"] * 1e3 - parts_of["aero"] - parts_of["centrifugal"] - gravity_of

    n = min(len(t), len(of["Time"]))
    keep = t[:n] >= 30.0
    print(f"\nRootMyb1 of blade 1, kN m, 30-{args.tmax:g} s (mean / std; correlation):")
    for name in ("aero", "centrifugal", "inertial"):
        a, b = parts_jx[name][:n][keep] / 1e3, parts_of[name][:n][keep] / 1e3
        print(f"  {name:12s} jaxrotor {a.mean():8.1f} / {a.std():6.1f}   OpenFAST {b.mean():8.1f} / {b.std():6.1f}   "
              f"corr {np.corrcoef(a, b)[0, 1]:.4f}")
    w = (of["Time"] > args.at - 1.5) & (of["Time"] < args.at + 1.5)
    k = int(np.flatnonzero(w)[np.argmax(of["RootMyb1"][w])])
    i = int(np.argmin(abs(t - of["Time"][k])))
    print(f"\nat the extreme t = {of['Time'][k]:.2f} s: RootMyb1 jaxrotor {myb_jx[i] / 1e3:.1f}, OpenFAST "
          f"{of['RootMyb1'][k]:.1f} kN m; tip {np.asarray(ld.tip_oop)[i, 0]:.3f} / {of['OoPDefl1'][k]:.3f} m")
    for name in ("aero", "centrifugal", "inertial"):
        print(f"  {name:12s} jaxrotor {parts_jx[name][i] / 1e3:8.1f}   OpenFAST {parts_of[name][k] / 1e3:8.1f} kN m")
    print("\n|transfer| aerodynamic -> inertial part (Welch, 1024 points at 20 Hz):")
    for label, aa, ii in (("jaxrotor", parts_jx["aero"][:n][keep], parts_jx["inertial"][:n][keep]),
                          ("OpenFAST", parts_of["aero"][:n][keep], parts_of["inertial"][:n][keep])):
        f, paa = welch(aa, fs=20.0, nperseg=1024)
        _, pai = csd(aa, ii, fs=20.0, nperseg=1024)
        h = np.abs(pai) / paa
        print(f"  {label}: " + ", ".join(f"{fq:.2f} Hz {np.interp(fq, f, h):.2f}" for fq in (0.34, 0.68, 1.02, 1.2,
                                                                                          1.36, 1.6, 2.0)))


if __name__ == "__main__":
    main()
