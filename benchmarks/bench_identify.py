"""Fault identification benchmark: a seeded Monte-Carlo over random ice faults, identified
by gradient descent through the simulation (:func:`jaxrotor.identify`), and a gradient-free
baseline (scipy's Nelder-Mead) on the same parameters and the same problem.

The acceptance case: 12 m/s steady wind, pitch 15 deg; the turbine runs intact from 10 rpm
to the steady state at 60 s, then ice appears on a random blade and element (2 to 15,
mass factor uniform in ``--factor-range``); rotor speed and the three out-of-plane tip
deflections are recorded for ``--window`` s at 20 Hz with the default sensor noise
(:data:`jaxrotor.system.SENSOR_NOISE`: 0.01 rpm, 5 mm) added, and fitted at ``--sample-rate``. Success: blade correct, element
within 1, mass factor within 5 %.

Run: ``python benchmarks/bench_identify.py [--trials 20] [--baseline 2] [--window 5]``
(``--trials 3 --baseline 1`` for a quick look).
"""

from __future__ import annotations

import os

os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})  # before JAX starts: jaxrotor.analysis.SINGLE_CPU_NOTE
import argparse  # noqa: E402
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


def record(turbine, case, y_onset, blade, element, factor, window, rng, signals=an.DEFAULT_SIGNALS):
    """A measured record: the fault from the onset, noise added to the fitted channels."""
    c = sy.Case(**{k: v for k, v in vars(case).items() if k not in ("faults", "sources")})
    c.faults = (sy.FaultSetting("ice", blade, element, factor=factor),)
    system, _, _ = sy.system_from_case(c, turbine)
    sim = sy.simulate(system, ONSET + window, y_onset, t0=ONSET, dt_save=0.05)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = sy.to_dataset(system, sim, attrs={**{k: v for k, v in vars(case).items()
                                                  if isinstance(v, (int, float, str))}, "fault_onset": ONSET})
    for name in signals:
        ds[name] = ds[name] + rng.normal(0.0, an.DEFAULT_NOISE_STD[name], ds[name].shape)
    return ds


def success(res, blade, element, factor):
    return (res.blade == blade, abs(res.element - element) <= 1, abs(res.mass_factor - factor) <= 0.05 * factor)


def baseline(ds, y_onset, args, blade, element, factor):
    """Nelder-Mead on the same B x m non-negative parameters (x = theta^2) and the same
    cost (data misfit + the L1 penalty), until it reaches the gradient method's accuracy
    or its budget of simulations."""
    problem = an.identification_problem(ds, "ice", signals=tuple(args.signals.split(",")), window=args.window,
                                        sample_rate=args.sample_rate, start_state=y_onset)
    n_data = int(problem.measured.size)
    lam = 1e-3 * n_data
    cost_fn = jax.jit(lambda x: 0.5 * jnp.sum(((an.model_signals(problem, x) - problem.measured)
                                               / problem.noise) ** 2) + lam * jnp.sum(x))
    shape = (problem.model.n_blades, problem.model.n_elements)
    calls, reached, t0 = [0], [None], time.perf_counter()

    def f(theta):
        calls[0] += 1
        x = theta.reshape(shape) ** 2
        if reached[0] is None:
            b, e = np.unravel_index(np.argmax(x), shape)
            ok = (b + 1 == blade, abs(e + 1 - element) <= 1, abs(1 + x[b, e] - factor) <= 0.05 * factor)
            if all(ok):
                reached[0] = (calls[0], time.perf_counter() - t0)
        return float(cost_fn(jnp.asarray(x)))

    f(np.full(shape[0] * shape[1], np.sqrt(0.02)))  # compile outside the clock
    calls[0], t0 = 0, time.perf_counter()
    out = scipy.optimize.minimize(f, np.full(shape[0] * shape[1], np.sqrt(0.02)), method="Nelder-Mead",
                                  options={"maxfev": args.baseline_budget, "xatol": 1e-4, "fatol": 1e-6})
    x = out.x.reshape(shape) ** 2
    b, e = np.unravel_index(np.argmax(x), shape)
    return dict(simulations=calls[0], wall_s=time.perf_counter() - t0, reached=reached[0], blade=b + 1,
                element=e + 1, mass_factor=1 + x[b, e])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--window", type=float, default=5.0)
    ap.add_argument("--sample-rate", type=float, default=10.0)
    ap.add_argument("--factor-range", type=float, nargs=2, default=(1.5, 3.0))
    ap.add_argument("--baseline", type=int, default=2, help="trials that also run the gradient-free baseline")
    ap.add_argument("--baseline-budget", type=int, default=2000, help="simulations the baseline may use")
    ap.add_argument("--max-iterations", type=int, default=15)
    ap.add_argument("--signals", default=",".join(an.DEFAULT_SIGNALS), help="the fitted channels (noise added)")
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    turbine = jr.windpact15()
    case = sy.Case(wind_speed=12.0, rpm=10.0, t_final=ONSET + args.window, dt_save=0.05)
    system, y0, _ = sy.system_from_case(case, turbine)
    y_onset = sy.simulate(system, ONSET, y0, dt_save=ONSET).y_end  # the intact steady state at 60 s
    rows, base_rows = [], []
    for k in range(args.trials):
        blade, element = int(rng.integers(1, 4)), int(rng.integers(2, 16))
        factor = float(rng.uniform(*args.factor_range))
        signals = tuple(args.signals.split(","))
        ds = record(turbine, case, y_onset, blade, element, factor, args.window, rng, signals)
        res = jr.identify(ds, "ice", signals=signals, window=args.window, sample_rate=args.sample_rate,
                          start_state=y_onset, max_iterations=args.max_iterations)
        ok = success(res, blade, element, factor)
        rows.append((k, blade, element, factor, res, ok))
        print(f"trial {k:2d}: true blade {blade} element {element:2d} factor {factor:.3f} -> blade {res.blade} "
              f"element {res.element:2d} factor {res.mass_factor:.3f} (+/- {res.crb['magnitude']:.3f}), "
              f"cost {res.cost:.1f} / {res.expected_cost:.0f}, {res.iterations} it, {res.simulations} sims, "
              f"{res.wall_s:.1f} s, {'ok' if all(ok) else ok}", flush=True)
        if k < args.baseline:
            b = baseline(ds, y_onset, args, blade, element, factor)
            base_rows.append(b)
            print(f"          Nelder-Mead: {b['simulations']} simulations, {b['wall_s']:.1f} s, reached the same "
                  f"accuracy: {b['reached'] or 'no'}, ended at blade {b['blade']} element {b['element']} "
                  f"factor {b['mass_factor']:.3f}", flush=True)
    n = len(rows)
    ok = np.array([r[5] for r in rows])
    walls = np.array([r[4].wall_s for r in rows])
    sims = np.array([r[4].simulations for r in rows])
    print(f"\njax {jax.__version__}, {jax.devices()}; {n} trials, window {args.window:g} s at "
          f"{args.sample_rate:g} Hz, seed {args.seed}")
    print(f"{'':<34}{'rate':>8}")
    for name, col in (("blade correct", 0), ("element within 1", 1), ("mass factor within 5 %", 2)):
        print(f"{name:<34}{ok[:, col].mean():>8.0%}")
    print(f"{'all three':<34}{ok.all(axis=1).mean():>8.0%}")
    print(f"gradient (LM): wall per identification {np.median(walls[1:] if n > 1 else walls):.1f} s median "
          f"(first, with compilation: {walls[0]:.1f} s), simulations {np.median(sims):.0f} median, each with "
          f"{rows[0][4].jacobian_columns} tangents")
    for b in base_rows:
        print(f"Nelder-Mead: {b['simulations']} simulations, {b['wall_s']:.1f} s, same accuracy reached "
              f"{'after %d simulations, %.1f s' % b['reached'] if b['reached'] else 'not within the budget'}")


if __name__ == "__main__":
    main()
