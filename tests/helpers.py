"""Shared helpers of the test suite (as diffrax's ``test/helpers.py``): central differences,
tree comparison, a fresh interpreter for code that must not share the test process, and
the solvers and models to parametrise over.

Import as ``from helpers import ...`` (``tests/`` is on the path through its conftest)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

import jaxrotor as jr
from jaxrotor import structure as S

#: every induction solver, for ``pytest.mark.parametrize("solver", INDUCTION_SOLVERS, ids=...)``
INDUCTION_SOLVERS = (jr.InflowAngleBracket(), jr.FixedPointInduction())
INDUCTION_SOLVER_IDS = ("bracket", "fixed-point")

#: every structural model of ``jaxrotor.system.build_system``
STRUCTURAL_MODELS = ("reduced", "fem", "elastodyn")


def worker_cpu() -> int:
    """The CPU a test's single-CPU subprocess is pinned to (:data:`jaxrotor.analysis.SINGLE_CPU_NOTE`):
    one per xdist worker (``gw0`` the first allowed CPU, ``gw1`` the second, ...), so that
    two workers' pinned subprocesses do not share one CPU while the other idles."""
    cpus = sorted(os.sched_getaffinity(0))
    worker = os.environ.get("PYTEST_XDIST_WORKER", "gw0")
    return cpus[int(worker[2:]) % len(cpus) if worker[2:].isdigit() else 0]


def central_difference(f, x, h: float):
    """Central difference ``(f(x + h e_i) - f(x - h e_i)) / 2h`` of ``f`` at ``x``: a scalar
    ``x`` gives ``f``'s derivative (shape of ``f(x)``); an array ``x`` the Jacobian with the
    input axis last (shape ``f(x).shape + x.shape``). Error O(h^2)."""
    x = jnp.asarray(x, float)
    if x.ndim == 0:
        return (jnp.asarray(f(x + h)) - jnp.asarray(f(x - h))) / (2.0 * h)
    cols = []
    for i in range(x.size):
        e = jnp.zeros(x.size).at[i].set(h).reshape(x.shape)
        cols.append((jnp.asarray(f(x + e)) - jnp.asarray(f(x - e))) / (2.0 * h))
    return jnp.stack(cols, axis=-1).reshape(jnp.shape(cols[0]) + x.shape)


def directional_difference(f, x, direction, h: float):
    """Central difference of ``f`` at ``x`` along ``direction`` (compare with ``grad . d``)."""
    return central_difference(lambda s: f(x + s * direction), 0.0, h)


def assert_tree_allclose(a, b, *, rtol: float = 1e-7, atol: float = 0.0) -> None:
    """Two pytrees have the same structure and every leaf agrees (numpy's ``assert_allclose``)."""
    leaves_a, tree_a = jax.tree_util.tree_flatten(a)
    leaves_b, tree_b = jax.tree_util.tree_flatten(b)
    assert tree_a == tree_b, f"tree structures differ: {tree_a} vs {tree_b}"
    for x, y in zip(leaves_a, leaves_b):
        np.testing.assert_allclose(np.asarray(x), np.asarray(y), rtol=rtol, atol=atol)


def run_python(code: str, timeout: float = 300.0) -> subprocess.CompletedProcess:
    """Run ``code`` in a fresh interpreter on the CPU (for ``equinox.error_if`` runs: after
    an error callback has raised inside a jitted computation, JAX's CPU runtime can hang a
    later computation of the same process, cf. jax-ml/jax#25861). Asserts a zero exit
    status and returns the completed process (``stdout``)."""
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=timeout,
                         env=dict(os.environ, JAX_PLATFORMS="cpu", EQX_ON_ERROR="raise"))
    assert run.returncode == 0, run.stderr[-3000:]
    return run


def uniform_blade(length=10.0, mass_density=5.0, stiffness=1.0e4, edge_stiffness=None):
    """A uniform untwisted cantilever blade (two stations): mass density kg/m, flap
    stiffness N m^2 (edge the same unless given); its length (m) is set by the radii given
    to the FEM (:func:`uniform_ops`)."""
    return jr.StructuralBlade(
        span_fraction=[0.0, 1.0],
        mass_density=[mass_density] * 2,
        flap_stiffness=[stiffness] * 2,
        edge_stiffness=[edge_stiffness or stiffness] * 2,
        structural_twist=[0.0, 0.0],
    )


def uniform_ops(n_elements=15, hub_radius=0.0, length=10.0, options=S.StructureOptions(), **kw):
    """FEM operators of :func:`uniform_blade` (``kw``) from ``hub_radius`` to
    ``hub_radius + length`` (m)."""
    return S.blade_fem_operators(uniform_blade(length=length, **kw), hub_radius, hub_radius + length, n_elements,
                                 options)


ROSCO_NREL5_DISCON = Path(__file__).parent / "data" / "rosco" / "NREL-5MW_DISCON.IN"
"""ROSCO's ``DISCON.IN`` of the NREL 5-MW turbine (``rosco`` 2.10.6 wheel,
``Examples/Test_Cases/NREL-5MW``, Apache-2.0)."""


def with_fields(text: str, values: dict) -> str:
    """A ``DISCON.IN`` text with the value part of each named field's line replaced
    (:func:`jaxrotor.io.set_discon_fields`)."""
    from jaxrotor.io import set_discon_fields

    return set_discon_fields(text, values)
