"""CPU cores for the sweep's processes (jaxrotor.sweeps._workers): processes of one host
claim different cores; every thread of a claiming process, XLA's thread pool included (it
starts later), runs on the claimed core; a process that dies gives its core back however it
dies; a process that finds no free core runs unpinned; a process started under ``taskset``
keeps to its cores. Each process is a fresh interpreter with its own lock directory
(``JAXROTOR_CORE_LOCKS``), so the suite's other processes do not take part."""

import os
import subprocess
import sys
import textwrap

import pytest

from jaxrotor import sweeps

pytestmark = pytest.mark.skipif(not sweeps.can_pin(), reason="no sched_setaffinity / flock here")

CORES = sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else []

#: a process that claims a core, starts XLA's thread pool with a compiled program, prints
#: its claim and the distinct masks of all its threads, then waits for a line on stdin
CLAIM = textwrap.dedent("""
    import os, sys
    from jaxrotor import sweeps
    if os.environ["RESTRICT"]:  # as if started by taskset -c RESTRICT
        os.sched_setaffinity(0, {int(c) for c in os.environ["RESTRICT"].split(",")})
    cores = sweeps.claim_cores(1)
    import jax, jax.numpy as jnp
    jax.jit(lambda a: (a @ a).sum())(jnp.ones((400, 400))).block_until_ready()
    masks = {tuple(sorted(os.sched_getaffinity(int(t)))) for t in os.listdir("/proc/self/task")}
    print(sorted(cores) if cores else None, sorted(masks), flush=True)
    sys.stdin.readline()
""")


def _start(lock_dir, cores=None):
    env = dict(os.environ, JAXROTOR_CORE_LOCKS=str(lock_dir), JAX_PLATFORMS="cpu",
               RESTRICT=",".join(map(str, cores or ())))
    return subprocess.Popen([sys.executable, "-c", CLAIM], env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            text=True)


def _claim(proc):
    line = proc.stdout.readline()
    assert line, "the claiming process ended without a line"
    claim, masks = line.split(" ", 1)
    return eval(claim), eval(masks)  # noqa: S307 - our own subprocess's repr of two lists


def _stop(*procs):
    for p in procs:
        if p.poll() is None:
            p.stdin.write("\n")
            p.stdin.flush()
            p.wait(timeout=60)


@pytest.mark.skipif(len(CORES) < 2, reason="needs two CPUs")
def test_two_processes_hold_different_cores_with_every_thread_on_them(tmp_path):
    a = _start(tmp_path)
    ca, ma = _claim(a)
    b = _start(tmp_path)
    cb, mb = _claim(b)
    try:
        assert ca == [CORES[0]] and cb == [CORES[1]]  # the lowest free core each
        assert ma == [tuple(ca)] and mb == [tuple(cb)]  # every thread, XLA's pool too
    finally:
        _stop(a, b)


def test_a_killed_process_gives_its_core_back_and_a_full_host_runs_unpinned(tmp_path):
    held = [_start(tmp_path) for _ in CORES]
    claims = [_claim(p)[0] for p in held]
    try:
        assert sorted(c[0] for c in claims) == CORES
        extra = _start(tmp_path)
        claim, masks = _claim(extra)
        _stop(extra)
        assert claim is None and masks == [tuple(CORES)]  # no core free: unpinned, the whole mask
        held[0].kill()  # SIGKILL: no clean-up of its own; the kernel drops its lock
        held[0].wait()
        again = _start(tmp_path)
        claim, _ = _claim(again)
        _stop(again)
        assert claim == claims[0]
    finally:
        _stop(*held[1:])


@pytest.mark.skipif(len(CORES) < 2, reason="needs two CPUs")
def test_a_process_keeps_to_the_cores_it_was_given(tmp_path):
    """Started as ``taskset -c LAST``: it claims that core, not the host's lowest free one."""
    p = _start(tmp_path, cores={CORES[-1]})
    claim, masks = _claim(p)
    _stop(p)
    assert claim == [CORES[-1]] and masks == [(CORES[-1],)]
