"""A reproducer of the XLA CPU runtime deadlock that makes ``identify`` pin itself to one CPU
(:data:`jaxrotor.analysis.SINGLE_CPU_NOTE`), for an upstream report and for checking a new
jaxlib.

Each repeat runs in a fresh child process with the CPU affinity given (``--cpus 0,1``: the
failing set-up; ``--cpus 0``: the pinned one), which compiles and then executes, several
times, a forward-mode Jacobian of a diffrax solve with its tangents vmapped:

- ``--case identify``: identify's own residual-and-Jacobian solve (the ice fault model, 45
  tangents, 1 s of a 12 m/s record with the reduced model on 15 elements): the case that
  hung 3 of 3 times on 2 CPUs with jaxlib 0.10.2 (2026-12-15);
- ``--case minimal``: jaxrotor-free: JAX, diffrax and optimistix only. A vector field with a
  Newton root solve per section inside (implicit differentiation, as the BEM's), 45
  tangents by ``vmap(jvp)``, inside ``lax.map``: the same structure in about 40 lines.

A child that does not finish within ``--timeout`` s is reported as hung, with its native
stacks (``py-spy dump --native``, where py-spy is installed) written beside the JSON. The
result is a table of (case, CPUs, repeat, outcome, stage reached, seconds).

Run: ``python benchmarks/xla_cpu_deadlock.py --case minimal --cpus 0,1 --repeats 3``.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import time

CHILD = r'''
import os, sys, time
cpus, case, executions = sys.argv[1], sys.argv[2], int(sys.argv[3])
os.sched_setaffinity(0, {int(c) for c in cpus.split(",")})  # before JAX starts
import jax
jax.config.update("jax_enable_x64", True)
import jax.numpy as jnp
t0 = time.perf_counter()

def stage(name):
    print(f"{name} {time.perf_counter() - t0:.2f}", flush=True)

if case == "minimal":
    import diffrax, optimistix as optx
    n_sections, n_tangents = 15, 45

    def induction(phi0, c):
        # one implicit equation per section, solved by Newton (implicit derivatives)
        fn = lambda phi, c: jnp.sin(phi) * (1.0 + c) - 0.3 * jnp.cos(phi) - c * 0.1
        return optx.root_find(fn, optx.Newton(rtol=1e-10, atol=1e-10), phi0, args=c, throw=False).value

    def field(t, y, p):
        q, v = y[:n_sections], y[n_sections:]
        c = p[:n_sections] + 0.1 * jnp.sin(t + q) + 0.01 * p[n_sections:].sum()
        phi = induction(jnp.full(n_sections, 0.3), c)
        force = jnp.sin(phi) ** 2 - 0.2
        return jnp.concatenate([v, force - (1.0 + p[:n_sections]) * q - 0.05 * v])

    def signals(p):
        sol = diffrax.diffeqsolve(diffrax.ODETerm(field), diffrax.Tsit5(), 0.0, 5.0, 1e-3,
                                  jnp.zeros(2 * n_sections), args=p,
                                  saveat=diffrax.SaveAt(ts=jnp.linspace(0.0, 5.0, 51)),
                                  stepsize_controller=diffrax.PIDController(rtol=1e-6, atol=1e-8),
                                  adjoint=diffrax.ForwardMode(), max_steps=100000)
        return sol.ys

    @jax.jit
    def jacobian(p, basis):
        one = lambda v: jax.jvp(signals, (p,), (v,))
        return jax.lax.map(lambda vs: jax.vmap(one, out_axes=(None, 0))(vs), basis)

    p = jnp.full(n_tangents, 0.1)
    basis = jnp.eye(n_tangents)[None]
    call = lambda: jax.block_until_ready(jacobian(p, basis))
else:
    import warnings
    import numpy as np
    import jaxrotor as jr
    from jaxrotor import analysis as an, system as sy
    from jaxrotor.analysis._forward import value_and_jacobian
    case_ = sy.Case(wind_speed=12.0, rpm=16.0, t_final=1.0, dt_save=0.05)
    system, y0, _ = sy.system_from_case(case_, jr.windpact15())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = sy.to_dataset(system, sy.simulate(system, 1.0, y0, dt_save=0.05),
                           attrs={k: v for k, v in vars(case_).items() if isinstance(v, (int, float, str))})
        problem = an.identification_problem(ds, "ice", window=1.0)
    n = problem.n_parameters
    args = (problem, np.ones(n), np.zeros(n), 0.0)
    call = lambda: value_and_jacobian(np.full(n, 0.1), args)
stage("built")
call()
stage("execution 1 (with compilation)")
for k in range(2, executions + 1):
    call()
    stage(f"execution {k}")
stage("done")
'''


def _native_stacks(pid: int) -> str:
    spy = shutil.which("py-spy") or os.path.join(os.path.dirname(sys.executable), "py-spy")
    if not os.path.exists(spy):
        return "(py-spy not installed: no native stacks)"
    try:
        return subprocess.run([spy, "dump", "--native", "--pid", str(pid)], capture_output=True, text=True,
                              timeout=60).stdout
    except (subprocess.SubprocessError, OSError) as err:
        return f"(py-spy failed: {err})"


def run_once(case: str, cpus: str, executions: int, timeout: float, stacks_path: str) -> dict:
    """One child: ``outcome`` ("completed", "hung" or "failed"), the last ``stage`` it
    printed and the seconds it ran."""
    env = dict(os.environ, JAX_PLATFORMS="cpu")
    t0 = time.perf_counter()
    child = subprocess.Popen([sys.executable, "-c", CHILD, cpus, case, str(executions)], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, env=env)
    try:
        out, err = child.communicate(timeout=timeout)
        outcome = "completed" if child.returncode == 0 else "failed"
    except subprocess.TimeoutExpired:
        with open(stacks_path, "w") as fh:
            fh.write(_native_stacks(child.pid))
        child.kill()
        out, err = child.communicate()
        outcome = "hung"
    lines = [ln for ln in out.splitlines() if ln.strip()]
    return dict(case=case, cpus=cpus, outcome=outcome, stage=lines[-1].rsplit(" ", 1)[0] if lines else "(none)",
                seconds=time.perf_counter() - t0, stderr=err[-2000:] if outcome == "failed" else "",
                stacks=stacks_path if outcome == "hung" else None)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--case", choices=("minimal", "identify"), default="minimal")
    ap.add_argument("--cpus", default="0,1", help="the children's CPU affinity, comma-separated CPU numbers")
    ap.add_argument("--repeats", type=int, default=3, help="fresh children")
    ap.add_argument("--executions", type=int, default=3, help="executions of the compiled Jacobian per child")
    ap.add_argument("--timeout", type=float, default=300.0, help="seconds before a child counts as hung")
    ap.add_argument("--json", default=None, help="write the rows to this JSON file")
    args = ap.parse_args()
    import jax
    import jaxlib

    rows = []
    base = os.path.splitext(args.json)[0] if args.json else "xla_cpu_deadlock"
    for k in range(args.repeats):
        row = run_once(args.case, args.cpus, args.executions, args.timeout, f"{base}_stacks_{k}.txt")
        rows.append(row)
        print(f"{row['case']:<9} cpus {row['cpus']:<5} repeat {k}: {row['outcome']:<9} at '{row['stage']}' "
              f"after {row['seconds']:.1f} s{'' if not row['stacks'] else ', stacks in ' + row['stacks']}", flush=True)
    print(f"\njax {jax.__version__}, jaxlib {jaxlib.__version__}, {os.cpu_count()} CPUs on the machine: "
          f"{sum(r['outcome'] == 'hung' for r in rows)} of {len(rows)} hung (timeout {args.timeout:g} s)")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(dict(args=vars(args), jax=jax.__version__, jaxlib=jaxlib.__version__, rows=rows), fh)


if __name__ == "__main__":
    main()
