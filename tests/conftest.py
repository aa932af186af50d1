"""Shared, session-scoped fixtures: the turbines and the compiled functions that many
tests call, so that each is compiled once per test session.

Compilation dominates the suite's time (its simulations are short), so the tests compile
for it: XLA's CPU backend without LLVM's expensive optimisation passes (about 30 % less
wall time on a compile-bound test, the same arithmetic), and a persistent compilation cache
shared by the two xdist workers and the tests' subprocesses (``--dist loadfile`` in
``pyproject.toml`` keeps a module's fixtures in one worker)."""

import gc
import os
import tempfile

os.environ["XLA_FLAGS"] = " ".join(filter(None, (os.environ.get("XLA_FLAGS"), "--xla_backend_optimization_level=0",
                                                 "--xla_llvm_disable_expensive_passes=true")))
os.environ.setdefault("JAX_COMPILATION_CACHE_DIR", os.path.join(tempfile.gettempdir(), "jaxrotor-tests-xla-cache"))
# equinox's checks as NaN, not as host callbacks: JAX never stores a program with host
# callbacks in the persistent cache, and every compiled solve has checks. The tests that
# check a raise inside a compiled function run it in a fresh interpreter in raise mode
# (helpers.run_python); the others see a failed check as the NaN it would otherwise hide
# behind the raise.
os.environ.setdefault("EQX_ON_ERROR", "nan")

import equinox as eqx  # noqa: E402
import jax  # noqa: E402
import pytest  # noqa: E402

import jaxrotor as jr  # noqa: E402

jax.config.update("jax_compilation_cache_dir", os.environ["JAX_COMPILATION_CACHE_DIR"])


@pytest.fixture(scope="module", autouse=True)
def _release_compiled_programs():
    """Drop JAX's in-memory compiled programs after each test module.

    Each program XLA's CPU backend keeps loaded holds three memory maps (code, read-only
    data, data) and its buffers; a worker that kept every program of its half of the suite
    reached 53,000 maps and 4.9 GB (measured), against Linux's default limit of 65,530 maps a
    process (``vm.max_map_count``), past which a compile's ``mmap`` fails and the worker
    dies (CI: "worker 'gw0' crashed" in the last test files). A module's programs are
    rarely used by the next module (other shapes, other options); those that are come back
    from the persistent cache (retraced, not recompiled)."""
    yield
    jax.clear_caches()
    gc.collect()


@pytest.fixture(scope="session")
def windpact():
    """The bundled WindPACT 1.5 MW, polars interpolated linearly (AeroDyn)."""
    return jr.windpact15()


@pytest.fixture(scope="session")
def windpact_ccblade():
    """The bundled WindPACT 1.5 MW with CCBlade's spline-smoothed polars."""
    return jr.windpact15("ccblade")


@pytest.fixture(scope="session")
def performance():
    """``rotor_performance`` under ``eqx.filter_jit`` (options and solver are static)."""
    return eqx.filter_jit(jr.rotor_performance)


@pytest.fixture(scope="session")
def sections():
    """``solve_sections`` under ``eqx.filter_jit``."""
    return eqx.filter_jit(jr.solve_sections)
