"""Fault identification benchmark: seeded Monte-Carlos over random faults, identified by
gradient descent through the simulation (:func:`jaxrotor.identify`), and a gradient-free
baseline (scipy's Nelder-Mead) on the same parameters and the same problem.

The set-up of every scenario: 12 m/s steady wind, pitch 15 deg; the turbine runs intact from
10 rpm to the steady state at 60 s, then the fault appears on a random blade (element 2 to
15 where it has one); the fitted signals are recorded for ``--window`` s at 20 Hz with the
default sensor noise (:data:`jaxrotor.system.SENSOR_NOISE`: 0.01 rpm, 5 mm) added, and fitted
at ``--sample-rate``. Scenarios (``--scenario``) and their success criteria:

- ``ice``: mass factor uniform in 1.5-3 (``--range``), rotor speed + the six tip
  deflections: blade correct, element within 1, mass factor within 5 %;
- ``ice-rotor-speed``: the same faults, rotor speed alone (``--signals RotSpeed``): blade
  correct and the mass moment (added mass x its radius, kg m) within 5 %; the element's
  success rate is reported as it is;
- ``pitch``: a pitch offset of 0.5-3 deg of either sign: blade correct, offset within
  0.1 deg;
- ``stiffness``: a stiffness loss of 10-40 % on an element: blade correct, element within 2;
- ``point-mass``: 100-500 kg at a radius uniform over elements 2-15: blade correct, mass
  within 5 %, radius within 1 m.

``--refine-window S``: the record is ``S`` s long (600: 10 minutes), the blade and element
are located on its first ``--window`` s and the magnitude (and the wind) refined on all of it
(identify's ``refine_window``).

``--wind-error STD``: the record is made at 12 m/s + N(0, STD) while its attributes say
12 m/s, and the mean wind speed is identified jointly (``fit_wind``); the state at the
onset is taken as known (the record's own: what a state estimate of the pre-fault record
gives). ``--turbulence TI``: a seeded IEC Kaimal field of that intensity, by default the same
for the record and the model (its seed is in the record's attributes); with ``--field
unknown`` the model does not know it and runs on the record's rotor-effective wind instead
(identify's ``inflow="estimated"``, which fits the mean wind jointly).

Run: ``python benchmarks/bench_identify.py --scenario ice [--trials 20] [--baseline 2]``
(``--trials 3 --baseline 1`` for a quick look).
"""

from __future__ import annotations

import os

os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})  # before JAX starts: jaxrotor.analysis.SINGLE_CPU_NOTE
import argparse  # noqa: E402
import json  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402

import jax  # noqa: E402
import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402
import scipy.optimize  # noqa: E402

import jaxrotor as jr  # noqa: E402
from jaxrotor import analysis as an  # noqa: E402
from jaxrotor import system as sy  # noqa: E402

ONSET = 60.0

#: scenario -> (fault kind identified, the default fitted signals, the default magnitude range)
SCENARIOS = {"ice": ("ice", an.DEFAULT_SIGNALS, (1.5, 3.0)),
             "ice-rotor-speed": ("ice", ("RotSpeed",), (1.5, 3.0)),
             "pitch": ("pitch-offset", an.DEFAULT_SIGNALS, (0.5, 3.0)),
             "stiffness": ("stiffness", an.DEFAULT_SIGNALS, (0.1, 0.4)),
             "point-mass": ("point-mass", an.DEFAULT_SIGNALS, (100.0, 500.0))}

#: what each scenario calls a success: (name, test(result, truth)) pairs
CRITERIA = {
    "ice": (("blade correct", lambda r, t: r.blade == t["blade"]),
            ("element within 1", lambda r, t: abs(r.element - t["element"]) <= 1),
            ("mass factor within 5 %", lambda r, t: abs(r.mass_factor - t["factor"]) <= 0.05 * t["factor"])),
    "ice-rotor-speed": (("blade correct", lambda r, t: r.blade == t["blade"]),
                        ("mass moment within 5 %", lambda r, t: abs(r.mass_moment_kgm - t["moment"])
                         <= 0.05 * t["moment"]),
                        ("element exact (reported only)", lambda r, t: r.element == t["element"]),
                        ("element within 1 (reported only)", lambda r, t: abs(r.element - t["element"]) <= 1)),
    "pitch": (("blade correct", lambda r, t: r.blade == t["blade"]),
              ("offset within 0.1 deg", lambda r, t: abs(r.pitch_offset_deg - t["offset"]) <= 0.1)),
    "stiffness": (("blade correct", lambda r, t: r.blade == t["blade"]),
                  ("element within 2", lambda r, t: abs(r.element - t["element"]) <= 2),
                  ("fraction within 0.05 (reported only)",
                   lambda r, t: abs(r.stiffness_fraction - t["fraction"]) <= 0.05)),
    "point-mass": (("blade correct", lambda r, t: r.blade == t["blade"]),
                   ("mass within 5 %", lambda r, t: abs(r.added_mass_kg - t["mass"]) <= 0.05 * t["mass"]),
                   ("radius within 1 m", lambda r, t: abs(r.radius_m - t["radius"]) <= 1.0)),
}
#: the criteria the acceptance counts (the others are reported only)
ACCEPTED = {k: tuple(n for n, _ in v if "reported only" not in n) for k, v in CRITERIA.items()}
#: what the gradient-free baseline must reach: every criterion with a magnitude (a blade and
#: element alone are hit by chance among the first simplex points)
BASELINE = {k: tuple(n for n, _ in v if "element exact" not in n and "element within 1 (" not in n)
            for k, v in CRITERIA.items()}


def draw(scenario, rng, value_range, masses, radii):
    """A random fault: its :class:`FaultSetting` and the truth to score against."""
    blade, element = int(rng.integers(1, 4)), int(rng.integers(2, 16))
    lo, hi = value_range
    if scenario in ("ice", "ice-rotor-speed"):
        factor = float(rng.uniform(lo, hi))
        moment = (factor - 1.0) * masses[blade - 1, element - 1] * radii[blade - 1, element - 1]
        return sy.FaultSetting("ice", blade, element, factor=factor), dict(blade=blade, element=element,
                                                                             factor=factor, moment=moment)
    if scenario == "pitch":
        offset = float(rng.uniform(lo, hi) * rng.choice((-1.0, 1.0)))
        return sy.FaultSetting("pitch_offset", blade, offset=offset), dict(blade=blade, offset=offset)
    if scenario == "stiffness":
        fraction = float(rng.uniform(lo, hi))
        return sy.FaultSetting("stiffness", blade, element, fraction=fraction), dict(blade=blade, element=element,
                                                                                       fraction=fraction)
    mass = float(rng.uniform(lo, hi))
    radius = float(rng.uniform(1.75 + 33.25 / 15, 35.0))  # elements 2-15 of 15
    return sy.FaultSetting("point_mass", blade, radius=radius, mass=mass), dict(blade=blade, mass=mass, radius=radius)


def record(turbine, case, y_onset, fault, window, rng, signals, wind_speed):
    """A measured record: the fault from the onset at ``wind_speed``, the case's
    attributes (its nominal wind), noise added to the fitted channels."""
    c = sy.Case(**{k: v for k, v in vars(case).items() if k not in ("faults", "sources")})
    c.faults, c.wind_speed = (fault,), wind_speed
    system, _, _ = sy.system_from_case(c, turbine)
    sim = sy.simulate(system, ONSET + window, y_onset, t0=ONSET, dt_save=0.05)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = sy.to_dataset(system, sim, attrs={**{k: v for k, v in vars(case).items()
                                                  if isinstance(v, (int, float, str))}, "fault_onset": ONSET})
    for name in signals:
        ds[name] = ds[name] + rng.normal(0.0, an.DEFAULT_NOISE_STD[name], ds[name].shape)
    return ds


def onset_state(turbine, case, wind_speed):
    """The intact state at the onset, at ``wind_speed``."""
    c = sy.Case(**{k: v for k, v in vars(case).items() if k not in ("faults", "sources")})
    c.wind_speed = wind_speed
    system, y0, _ = sy.system_from_case(c, turbine)
    return sy.simulate(system, ONSET, y0, dt_save=ONSET).y_end


def baseline(ds, y_onset, args, kind, signals, scenario, truth, lm_cost):
    """Nelder-Mead on the same parameters and the same cost (data misfit, plus the L1
    penalty for the per-element kinds), until its budget of simulations is spent. Two
    marks: when every criterion of :data:`BASELINE` first holds at a point it evaluates
    (``reached``), and when its data misfit first comes within 1 of Levenberg-Marquardt's
    final cost ``lm_cost`` (``reached_cost``: the same fit, a change of the misfit of 1
    being about one standard deviation of one parameter). For the stiffness loss, whose
    criteria (a blade and an element within 2) the first simplex points can hit by chance,
    ``reached_cost`` is the mark."""
    problem = an.identification_problem(ds, kind, signals=signals, window=args.window, sample_rate=args.sample_rate,
                                        start_state=y_onset, fit_wind=args.wind_error > 0 or args.field == "unknown",
                                        inflow="estimated" if args.field == "unknown" else "record")
    elementwise = kind in ("ice", "stiffness")
    lam = 1e-3 * 2.0 * an._identify._expected_cost(problem) if elementwise else 0.0  # identify's
    nb, npar = problem.model.n_blades, problem.model.n_parameters
    def misfit(x):  # identify's data misfit (whitened with an estimated inflow)
        r = (an.model_signals(problem, x) - problem.measured) / problem.noise
        return 0.5 * jnp.sum((r if problem.whitening is None else an._whitening.whiten(r, problem.whitening)) ** 2)

    misfit_and_cost = jax.jit(lambda x: (lambda m: (m, m + lam * jnp.sum(x[:nb * npar])))(misfit(x)))
    calls, reached, reached_cost, t0 = [0], [None], [None], time.perf_counter()
    n = problem.n_parameters

    def to_x(theta):
        x = np.array(theta, float)
        if elementwise:
            x[:nb * npar] = x[:nb * npar] ** 2
        return x

    def f(theta):
        calls[0] += 1
        x = to_x(theta)
        if reached[0] is None and all(test(_as_result(x, problem, kind), truth) for name, test in
                                      CRITERIA[scenario] if name in BASELINE[scenario]):
            reached[0] = (calls[0], time.perf_counter() - t0)
        misfit, cost = (float(v) for v in misfit_and_cost(jnp.asarray(x)))
        if reached_cost[0] is None and misfit <= lm_cost + 1.0:
            reached_cost[0] = (calls[0], time.perf_counter() - t0)
        return cost

    start = np.zeros(n)
    if elementwise:
        start[:nb * npar] = np.sqrt(0.02)
    f(start)  # compile outside the clock
    calls[0], reached[0], reached_cost[0], t0 = 0, None, None, time.perf_counter()
    scipy.optimize.minimize(f, start, method="Nelder-Mead",
                            options={"maxfev": args.baseline_budget, "xatol": 1e-4, "fatol": 1e-6})
    return dict(simulations=calls[0], wall_s=time.perf_counter() - t0, reached=reached[0],
                reached_cost=reached_cost[0], lm_cost=lm_cost)


class _Point:
    """The fault a parameter vector stands for, scored like an :class:`Identification`."""

    def __init__(self, **kw):
        self.__dict__.update(kw)


def _as_result(x, problem, kind):
    nb, m = problem.model.n_blades, problem.model.n_elements
    if kind == "pitch-offset":
        b = int(np.argmax(np.abs(x[:nb])))
        return _Point(blade=b + 1, pitch_offset_deg=float(x[b]))
    xf = x[:nb * m].reshape(nb, m)
    b, e = np.unravel_index(np.argmax(xf), xf.shape)
    frac = 1.0 - np.exp(-xf[b, e])
    return _Point(blade=b + 1, element=e + 1, mass_factor=1.0 + xf[b, e], stiffness_fraction=frac)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenario", choices=tuple(SCENARIOS), default="ice")
    ap.add_argument("--trials", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--window", type=float, default=5.0)
    ap.add_argument("--refine-window", type=float, default=None,
                    help="the record's length and the refinement's window, s (identify's refine_window; "
                         "600: 10 minutes of data)")
    ap.add_argument("--sample-rate", type=float, default=10.0)
    ap.add_argument("--range", type=float, nargs=2, default=None, help="the fault magnitude's range")
    ap.add_argument("--wind-error", type=float, default=0.0,
                    help="std of the record's wind about the nominal 12 m/s, m/s (> 0: fit_wind)")
    ap.add_argument("--turbulence", type=float, default=None, help="turbulence intensity of a seeded field")
    ap.add_argument("--field", choices=("known", "unknown"), default="known",
                    help="with --turbulence: the model knows the field (its seed) or runs on the record's "
                         "rotor-effective wind (identify's inflow='estimated')")
    ap.add_argument("--baseline", type=int, default=0, help="trials that also run the gradient-free baseline")
    ap.add_argument("--baseline-budget", type=int, default=1500, help="simulations the baseline may use")
    ap.add_argument("--max-iterations", type=int, default=15)
    ap.add_argument("--signals", default=None, help="the fitted channels (noise added)")
    ap.add_argument("--induction-solver", choices=sy.INDUCTION_SOLVERS, default="table",
                    help="the BEMT's induction solve of the record and of every simulation of the fit")
    ap.add_argument("--json", default=None, help="write the trials to this JSON file")
    ap.add_argument("--only", default=None,
                    help="comma-separated trial numbers to run (0-based); the others are drawn, not run, so that "
                         "these see the same faults and noise as in a full run")
    args = ap.parse_args()
    try:
        only = None if args.only is None else {int(k) for k in args.only.split(",")}
    except ValueError:
        ap.error(f"--only: comma-separated trial numbers, got {args.only!r}")
    if only is not None and not all(0 <= k < args.trials for k in only):
        ap.error(f"--only: trial numbers in 0..{args.trials - 1} (--trials {args.trials}), got {args.only!r}")
    if args.field == "unknown" and args.turbulence is None:
        ap.error("--field unknown needs --turbulence (a steady record's field is its attributes' wind)")
    inflow = "estimated" if args.field == "unknown" else "record"
    kind, default_signals, default_range = SCENARIOS[args.scenario]
    signals = tuple(args.signals.split(",")) if args.signals else default_signals
    value_range = tuple(args.range) if args.range else default_range
    rng = np.random.default_rng(args.seed)
    turbine = jr.windpact15()
    extra = {} if args.turbulence is None else dict(turbulence_seed=args.seed + 1,
                                                    turbulence_intensity=args.turbulence)
    record_s = max(args.window, args.refine_window or 0.0)
    case = sy.Case(wind_speed=12.0, rpm=10.0, t_final=ONSET + record_s, dt_save=0.05,
                   induction_solver=args.induction_solver, **extra)
    system, _, _ = sy.system_from_case(case, turbine)
    masses, radii = an._identify._element_masses(system), an._identify._element_radii(system)
    y_nominal = onset_state(turbine, case, 12.0)  # the intact steady state at 60 s
    rows, base_rows = [], []
    names = [n for n, _ in CRITERIA[args.scenario]]
    for k in range(args.trials):
        fault, truth = draw(args.scenario, rng, value_range, masses, radii)
        wind = 12.0 + (float(rng.normal(0.0, args.wind_error)) if args.wind_error > 0 else 0.0)
        if only is not None and k not in only:  # the noise it would draw (scaled standard normals)
            for _ in signals:
                rng.standard_normal(int(round(record_s / 0.05)) + 1)
            continue
        y_onset = y_nominal if wind == 12.0 else onset_state(turbine, case, wind)
        ds = record(turbine, case, y_onset, fault, record_s, rng, signals, wind)
        res = jr.identify(ds, kind, signals=signals, window=args.window, sample_rate=args.sample_rate,
                          start_state=y_onset, max_iterations=args.max_iterations, fit_wind=args.wind_error > 0 or args.field == "unknown",
                          refine_window=args.refine_window, inflow=inflow)
        ok = tuple(bool(test(res, truth)) for _, test in CRITERIA[args.scenario])
        rows.append(dict(trial=k, truth=truth, wind=wind, ok=ok, cost=res.cost, expected=res.expected_cost,
                         iterations=res.iterations, simulations=res.simulations, wall_s=res.wall_s,
                         converged=res.converged, found=dict(blade=res.blade, element=res.element,
                                                             magnitude=res.magnitude, radius_m=res.radius_m,
                                                             mass_moment_kgm=res.mass_moment_kgm,
                                                             wind_speed=res.wind_speed),
                         crb=res.crb.get("magnitude"), history=res.history, columns=res.jacobian_columns,
                         candidates=res.candidates, message=res.message))
        wind_note = "" if res.wind_speed is None else f", wind {wind:.3f} -> {res.wind_speed:.3f} m/s"
        print(f"trial {k:2d}: true {truth} -> blade {res.blade} element {res.element} {res.magnitude_name} "
              f"{res.magnitude:.4g} (+/- {res.crb['magnitude']:.2g}){wind_note}, cost {res.cost:.1f} / "
              f"{res.expected_cost:.0f}, {res.iterations} it, {res.simulations} sims, {res.wall_s:.1f} s, "
              f"{'ok' if all(o for o, n in zip(ok, names) if n in ACCEPTED[args.scenario]) else ok}", flush=True)
        if args.json:  # after every trial: a run stopped for time keeps what it did
            with open(args.json, "w") as fh:
                json.dump(dict(args=vars(args), criteria=names, rows=rows, baseline=base_rows), fh, default=float)
        if k < args.baseline and kind != "point-mass":  # (its baseline: not written)
            b = baseline(ds, y_onset, args, kind, signals, args.scenario, truth, res.cost)
            base_rows.append(dict(b, lm_simulations=res.simulations, lm_wall_s=res.wall_s))
            print(f"          Nelder-Mead: {b['simulations']} simulations, {b['wall_s']:.1f} s, reached the same "
                  f"accuracy: {b['reached'] or 'no'}, LM's cost: {b['reached_cost'] or 'no'}", flush=True)
    n = len(rows)
    ok = np.array([r["ok"] for r in rows])
    accepted = np.array([[o for o, nm in zip(r["ok"], names) if nm in ACCEPTED[args.scenario]] for r in rows])
    walls = np.array([r["wall_s"] for r in rows])
    sims = np.array([r["simulations"] for r in rows])
    print(f"\njax {jax.__version__}, {jax.devices()}; scenario {args.scenario} ({kind}; signals "
          f"{','.join(signals)}), {n} trials, range {value_range[0]:g}-{value_range[1]:g}, window {args.window:g} s "
          f"{'' if args.refine_window is None else f'(refined on {args.refine_window:g} s) '}"
          f"at {args.sample_rate:g} Hz, seed {args.seed}, wind error {args.wind_error:g} m/s"
          f"{'' if args.turbulence is None else f', turbulence {args.turbulence:g} (field {args.field})'}")
    print(f"{'':<40}{'rate':>8}")
    for j, name in enumerate(names):
        print(f"{name:<40}{ok[:, j].mean():>8.0%}")
    print(f"{'all accepted criteria':<40}{accepted.all(axis=1).mean():>8.0%}")
    print(f"{'converged (noise-consistent cost)':<40}{np.mean([r['converged'] for r in rows]):>8.0%}")
    print(f"gradient (LM): wall per identification {np.median(walls[1:] if n > 1 else walls):.1f} s median "
          f"(first, with compilation: {walls[0]:.1f} s), simulations {np.median(sims):.0f} median, each with "
          f"{rows[0]['columns']} tangents")
    for b in base_rows:
        mark = b["reached_cost"] if args.scenario == "stiffness" else b["reached"]  # (baseline's docstring)
        what = "LM's cost" if args.scenario == "stiffness" else "same accuracy"
        reached = ("after %d simulations, %.1f s" % tuple(mark)) if mark else "not within the budget"
        ratio = (f"; ratio of simulations {mark[0] / b['lm_simulations']:.0f} x, of wall time "
                 f"{mark[1] / b['lm_wall_s']:.1f} x" if mark else "")
        print(f"Nelder-Mead: {b['simulations']} simulations, {b['wall_s']:.1f} s, {what} reached "
              f"{reached} (LM: {b['lm_simulations']} simulations, {b['lm_wall_s']:.1f} s){ratio}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(dict(args=vars(args), criteria=names, rows=rows, baseline=base_rows), fh, default=float)


if __name__ == "__main__":
    main()
