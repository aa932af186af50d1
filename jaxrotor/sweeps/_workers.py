r"""CPU cores for the sweep's processes: each worker holds cores of its own.

XLA's CPU runtime runs a compiled program's operations on a thread pool spread over every
core the process may use. A load-case member is a long sequence of small operations (a
vector field of a few hundred states, one step at a time), which that pool gains nothing
from: on a machine whose other cores are busy (the other workers, other jobs) the threads
wait on each other. Measured on the 2-core machine of 2026-12-23 (README, "Throughput"): a
600 s GDW member took 0.7-0.8 s warm in a process pinned to one core and 2.6-2.7 s
unpinned, and an unpinned 2-worker ``LocalCluster`` scaled x1.37 over one worker.

So a worker process claims cores for as long as it lives (:func:`claim_cores`): one lock
file per core of its host (``fcntl.flock``, in :func:`lock_dir`), the lowest free cores of
the set the process may use, and every thread of the process is pinned to them
(``os.sched_setaffinity`` on each thread: those XLA starts later inherit it). The lock is
the operating system's: it is released when the process ends, however it ends, so a worker
that Dask restarts after a crash claims a core again and two sweeps on one host share its
cores without a coordinator. A process that finds no free core (more processes than cores)
runs unpinned, and says so in its chunks' ``worker`` field. On a system without
``sched_setaffinity`` or ``flock`` (macOS, Windows) nothing is pinned.

A sweep in this process (``--workers 1``) is not pinned: on an otherwise idle machine its
XLA pool gains from the idle cores (measured 2026-12-24, the 11 x 2 x 600 s GDW sweep on 2
cores: 208 simulated s per s unpinned, 176 pinned to one core), and a user's own process
keeps its affinity. Measured the same day: 2 pinned workers 406 simulated s per s (394
through a ``dask scheduler``), 2 unpinned ones 278 (276).
"""

from __future__ import annotations

import contextlib
import os
import tempfile

try:
    import fcntl
except ImportError:  # pragma: no cover - Windows
    fcntl = None

#: the directory of the per-core lock files (``core-<k>.lock``), shared by this user's processes
#: on a host; the environment variable ``JAXROTOR_CORE_LOCKS`` names another (tests: their own)
LOCK_DIR = os.path.join(tempfile.gettempdir(), f"jaxrotor-cores-{os.getuid() if hasattr(os, 'getuid') else 0}")


def lock_dir() -> str:
    """The lock files' directory: ``$JAXROTOR_CORE_LOCKS`` or :data:`LOCK_DIR`."""
    return os.environ.get("JAXROTOR_CORE_LOCKS") or LOCK_DIR


#: the claim of this process: ``(cores, open lock files)`` (the files stay open while it lives)
_HELD: dict = {}


def can_pin() -> bool:
    """Whether this system can pin threads to cores (Linux: ``sched_setaffinity`` and ``flock``)."""
    return fcntl is not None and hasattr(os, "sched_setaffinity") and os.path.isdir("/proc/self/task")


def pin_threads(cores) -> None:
    """Pin every thread of this process to ``cores`` (a set of CPU numbers).

    ``os.sched_setaffinity(0, ...)`` sets the calling thread's mask only (Linux), so each
    thread of ``/proc/self/task`` is set; a thread that ends meanwhile is skipped.
    """
    for tid in os.listdir("/proc/self/task"):
        with contextlib.suppress(ProcessLookupError, FileNotFoundError):
            os.sched_setaffinity(int(tid), cores)


def claim_cores(n: int = 1) -> frozenset[int] | None:
    """Claim ``n`` free cores of this host for this process and pin its threads to them.

    A second call returns the cores already held. The candidates are the cores this
    process may use (``taskset`` or a cgroup's set are kept); a Dask worker that its nanny
    restarts inherits the nanny's, which is never pinned.

    Args:
        n: the cores wanted (a worker's threads).

    Returns:
        The cores held, or None where there are not ``n`` free ones (or no pinning here):
        the process then runs unpinned.
    """
    if "cores" in _HELD:
        return _HELD["cores"]
    if not can_pin():
        return None
    allowed = set(os.sched_getaffinity(0))
    directory = lock_dir()
    try:
        os.makedirs(directory, exist_ok=True)
    except OSError:
        return None
    files = []
    for core in sorted(allowed):
        if len(files) == n:
            break
        try:
            fh = open(os.path.join(directory, f"core-{core}.lock"), "a")  # noqa: SIM115 - held while the process lives
        except OSError:
            continue
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:  # another process holds it
            fh.close()
            continue
        files.append((core, fh))
    if len(files) < n:
        for _, fh in files:
            fh.close()
        return None
    cores = frozenset(core for core, _ in files)
    pin_threads(cores)
    _HELD.update(cores=cores, files=[fh for _, fh in files])
    return cores


def describe(cores) -> str:
    """``"core 1"``, ``"cores 0,1"`` or ``"unpinned"``: how a chunk's process ran."""
    if not cores:
        return "unpinned"
    cs = sorted(cores)
    if len(cs) == 1:
        return f"core {cs[0]}"
    return f"cores {','.join(map(str, cs))}"
