"""Reduced structural models against the full FEM in the coupled simulation.

15 m/s, pitch 15 deg, rotor-elastic coupling on, started from the steady rotor speed with
the blades undeflected; compares the tip deflections and the rotor speed over the last
half of the run (each with its default solver: Tsit5 for the reduced models, the
Rosenbrock-W method for the FEM). Prints a table.

Run: ``python benchmarks/compare_fem_reduced.py [--seconds 30]``.
"""

from __future__ import annotations

import argparse
import time

import jax
import numpy as np

import jaxrotor as jr
from jaxrotor import system as sy


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=30.0)
    args = ap.parse_args()
    turbine = jr.windpact15()
    rows = []
    for label, kw in (("FEM 60 DOF/blade", dict(structural_model="fem")),
                      ("reduced 1 flap + 1 edge", dict(n_flap=1, n_edge=1)),
                      ("reduced 2 flap + 1 edge (default)", dict(n_flap=2, n_edge=1)),
                      ("reduced 4 flap + 4 edge", dict(n_flap=4, n_edge=4))):
        system = sy.build_system(turbine, wind=15.0, pitch=np.radians(15.0), **kw)
        y0 = sy.initial_state(system, jr.units.rpm_to_rad_s(20.1))
        t0 = time.perf_counter()
        sim = sy.simulate(system, args.seconds, y0, dt_save=0.01)
        jax.block_until_ready(sim.states.rotor_speed)
        wall = time.perf_counter() - t0
        ds = sy.to_dataset(system, sim)
        late = ds.sel(Time=slice(args.seconds / 2, None))
        rows.append((label, float(late["OoPDefl1"].mean()), float(np.ptp(late["OoPDefl1"].values)),
                     float(late["IPDefl1"].mean()), float(np.ptp(late["IPDefl1"].values)),
                     float(late["RotSpeed"].mean()), wall, late))
    ref = rows[0]
    print(f"{'model':<36}{'OoP mean':>10}{'OoP p2p':>10}{'IP mean':>10}{'IP p2p':>10}{'rpm':>10}"
          f"{'max |dOoP| vs FEM':>19}{'wall s':>8}")
    for r in rows:
        diff = float(np.max(np.abs(r[7]["OoPDefl1"].values - ref[7]["OoPDefl1"].values)))
        print(f"{r[0]:<36}{r[1]:>10.4f}{r[2]:>10.4f}{r[3]:>10.4f}{r[4]:>10.4f}{r[5]:>10.4f}{diff:>19.2e}{r[6]:>8.1f}")


if __name__ == "__main__":
    main()
