"""The thesis' broken-blade runs (ch. 6.4, Figs. 6.5-6.7): levels before and after the break
and the dominant frequency of the oscillation it leaves.

Blade 3 breaks at node 3 (of 15) at 50 s, at 12 and 14 m/s, pitch 15 deg; and at node 8 at
12 m/s; the CLI's defaults otherwise (reduced 2 + 1 modes, rotor-elastic coupling on), the
same as ``jaxrotor simulate --wind 12 --tmax 80 --break 3:3:50``. Levels are means over
40-50 s (before) and 65-80 s (after); the frequency is the largest peak of the spectrum of
the rotor speed over 55-80 s (Hann window, mean and linear trend removed). With
``--gdw`` the same cases run with the generalized dynamic wake, whose induction the blades
share (the steady BEMT solves each blade's annuli on their own).

Usage: ``python benchmarks/broken_blade.py [--gdw] [--tmax 80]``
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from jaxrotor import system as sy
from jaxrotor import windpact15

CASES = [(12.0, 3), (14.0, 3), (12.0, 8)]
#: start near the intact steady speed (rpm) so that 50 s settle the run
START_RPM = {12.0: 16.4, 14.0: 18.6}
CHANNELS = [("RotSpeed", "rpm"), ("RotTorq", "kN m"), ("RotThrust", "kN"), ("B1AeroTorq", "kN m"),
            ("B3AeroTorq", "kN m"), ("GenPwr", "kW"), ("AB1N008AxInd", "-")]


def dominant_frequency(t, x):
    """The largest spectral peak above 0.05 Hz of ``x(t)`` (uniform ``t``), Hz."""
    x = x - np.polyval(np.polyfit(t, x, 1), t)
    spec = np.abs(np.fft.rfft(x * np.hanning(len(x)), n=8 * len(x)))
    f = np.fft.rfftfreq(8 * len(x), t[1] - t[0])
    keep = f > 0.05
    return float(f[keep][np.argmax(spec[keep])])


def run(wind, node, t_final, inflow):
    case = sy.Case(wind_speed=wind, t_final=t_final, inflow_model=inflow, rpm=START_RPM[wind],
                   faults=({"kind": "break", "blade": 3, "node": node, "time": 50.0},)).validate()
    system, y0, solver = sy.system_from_case(case, windpact15())
    t0 = time.perf_counter()
    sim = sy.simulate(system, t_final, y0, solver=solver)
    wall = time.perf_counter() - t0
    return sy.to_dataset(system, sim), wall


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gdw", action="store_true", help="the generalized dynamic wake instead of the BEMT")
    ap.add_argument("--tmax", type=float, default=80.0, help="end time, s (the break is at 50 s)")
    args = ap.parse_args()
    inflow = "gdw" if args.gdw else "bemt"
    for wind, node in CASES:
        ds, wall = run(wind, node, args.tmax, inflow)
        t = ds.Time.values
        before, after, osc = (t >= 40) & (t <= 50), t >= 65, t >= 55
        rpm = ds.RotSpeed.values
        print(f"\n{wind:g} m/s, blade 3 broken at node {node} at 50 s ({inflow}; {wall:.1f} s wall incl. compile; "
              f"means over 40-50 s and 65-{args.tmax:g} s)")
        print(f"  {'channel':<14} {'before':>10} {'after':>10} {'change':>8}")
        for ch, unit in CHANNELS:
            v = ds[ch].values
            b, a = float(np.mean(v[before])), float(np.mean(v[after]))
            print(f"  {ch + ' [' + unit + ']':<22} {b:10.4g} {a:10.4g} {100 * (a / b - 1):+7.1f} %")
        f_osc = dominant_frequency(t[osc], rpm[osc])
        p2p = float(np.ptp(rpm[after]))
        print(f"  rotor-speed oscillation after the break: {f_osc:.3f} Hz (1P = {np.mean(rpm[after]) / 60:.3f} Hz), "
              f"peak to peak {p2p:.3f} rpm; energy the lost part took: {ds.attrs['energy_lost_at_break_J'] / 1e3:.1f} kJ")


if __name__ == "__main__":
    main()
