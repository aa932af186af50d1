"""``jaxrotor sweep``: a load-case sweep (IEC DLC 1.2 style: wind bins x shear exponents x
turbulence seeds, the baseline controller) with its per-bin statistics, damage-equivalent
loads, power curve and AEP (:func:`jaxrotor.sweeps.run_load_cases`).

The flags are the declarations of :class:`jaxrotor.sweeps.LoadCaseSettings`, the turbine's
(``--fst``, ``--polars``), ``--out`` and ``--json``.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

from .._settings import Setting, given, value
from ..sweeps import load_case_settings
from . import _common as c

HELP = ("sweep wind bins, shear exponents and turbulence seeds with the baseline controller: per-bin statistics, "
        "damage-equivalent loads, power curve and AEP")

OUT = Setting("out", str, "directory of the results (sweep.nc, bins.csv, power_curve.png, del.png; members/: the "
                         "finished chunks, from which a sweep started again resumes)",
              default="out/sweep", metavar="DIR", key="")
SETTINGS = (*load_case_settings(), *c.TURBINE_SETTINGS, OUT, c.JSON)


def add_arguments(parser) -> None:
    """Add the arguments of ``jaxrotor sweep``.

    Args:
        parser: the command's parser.
    """
    c.add_all(parser, SETTINGS)


def run(args) -> int:
    """Run the sweep, write its files and print its summary (a table, or one JSON object
    with ``--json``).

    Args:
        args: the parsed arguments.

    Returns:
        The exit status: 0 when every member finished, 1 when some failed (recorded in
        the dataset and the summary).
    """
    import sys

    from ..plots import plot_del_curve, plot_power_curve
    from ..sweeps import LoadCaseSettings, bin_table, lifetime_summary, run_load_cases
    from ..system import write_netcdf

    kw, sources = {}, {}
    for s in load_case_settings():
        got = given(args, s.name)
        if got is not None:
            kw[s.name], sources[s.name] = got
    settings = LoadCaseSettings(**kw, sources=sources).validate()
    as_json = bool(value(args, c.JSON))
    out = Path(value(args, OUT))
    turbine = c.turbine(args)
    log = (lambda text: print(text, file=sys.stderr, flush=True)) if as_json else (lambda t: print(t, flush=True))
    out.mkdir(parents=True, exist_ok=True)
    ds = run_load_cases(turbine, settings, progress=log, store=out / "members")
    write_netcdf(ds, out / "sweep.nc")
    rows = bin_table(ds)
    with open(out / "bins.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    plot_power_curve(ds, out / "power_curve.png")
    plot_del_curve(ds, out / "del.png")
    life = lifetime_summary(ds)
    a = ds.attrs
    summary = {
        "members": int(a["members"]), "failed": int(a["failed"]), "wall_s": float(a["wall_s"]),
        "simulated_s": float(a["simulated_s"]), "throughput": float(a["throughput"]),
        "compile_s": float(a["compile_s"]), "workers": int(a["workers"]),
        "resumed_members": int(a["resumed_members"]), "window_s": [float(a["transient_s"]), float(a["tmax_s"])],
        "aep_MWh": life["aep_MWh"], "wind_class": life["wind_class"],
        "lifetime_DEL": life["lifetime_DEL"], "out": str(out),
        "bins": [{"wind": r["wind"], "shear": r["shear"], "members": r["members"], "failed": r["failed"],
                  "power_kW_mean": r["power_kW_mean"], "power_kW_std": r["power_kW_std"],
                  "rotor_speed_rpm_mean": r["rotor_speed_rpm_mean"], "pitch_deg_mean": r["pitch_deg_mean"],
                  **{f"{k}_DEL_{'kN' if k == 'RotThrust' else 'kNm'}": r[f"{k}_DEL"]
                     for k in ("RootMyb1", "RootMxb1", "RotTorq", "RotThrust")}} for r in rows],
    }
    if as_json:
        print(json.dumps(_finite(summary)))
        return 0 if summary["failed"] == 0 else 1
    print(f"\n{summary['members']} members ({summary['failed']} failed), statistics over "
          f"{a['transient_s']:g}-{a['tmax_s']:g} s of each; {summary['wall_s']:.1f} s wall, of which "
          f"{summary['compile_s']:.1f} s the first chunk with compilation; "
          + (f"throughput {summary['throughput']:.1f} simulated s per wall s (warm chunks)"
             if summary["throughput"] == summary["throughput"] else "throughput not measured (one chunk: every "
             "member ran with the compilation; --chunk smaller than the members)"))
    print(f"{'wind m/s':>9} {'shear':>6} {'power kW':>10} {'+/-':>7} {'rpm':>7} {'pitch deg':>10} "
          f"{'RootMyb1 DEL kNm':>17} {'RootMxb1 DEL kNm':>17}")
    for r in rows:
        print(f"{r['wind']:>9.3g} {r['shear']:>6.3g} {r['power_kW_mean']:>10.1f} {r['power_kW_std']:>7.1f} "
              f"{r['rotor_speed_rpm_mean']:>7.2f} {r['pitch_deg_mean']:>10.2f} {r['RootMyb1_DEL']:>17.1f} "
              f"{r['RootMxb1_DEL']:>17.1f}")
    aep = "-" if life["aep_MWh"] is None else f"{life['aep_MWh']:.0f} MWh"
    dels = ", ".join(f"{k} {v:.1f}" for k, v in life["lifetime_DEL"].items() if v is not None)
    print(f"IEC class {life['wind_class']} (Rayleigh, mean {life['mean_wind_speed']:g} m/s), shear {life['shear']:g}: "
          f"AEP {aep}; lifetime 1 Hz DELs (kN m, kN): {dels}")
    print(f"wrote {out / 'sweep.nc'}, {out / 'bins.csv'}, {out / 'power_curve.png'}, {out / 'del.png'}")
    return 0 if summary["failed"] == 0 else 1


def _finite(tree):
    """The summary with every NaN as None (JSON has no NaN)."""
    if isinstance(tree, dict):
        return {k: _finite(v) for k, v in tree.items()}
    if isinstance(tree, list):
        return [_finite(v) for v in tree]
    if isinstance(tree, float) and tree != tree:
        return None
    return tree
