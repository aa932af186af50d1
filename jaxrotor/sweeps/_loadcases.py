r"""Load-case sweeps: the power-production fatigue cases of IEC 61400-1 (DLC 1.2) on one
machine, the closed-loop baseline controller in every member.

Members are the product of the wind bins (hub-height mean speeds, cut-in to cut-out), the
shear exponents and the turbulence seeds: member $k$ runs an IEC Kaimal field
(:func:`jaxrotor.wind.generate_turbulence`, NTM of the chosen turbulence category, seed
``seed + k``) for ``tmax`` s with the baseline controller
(:func:`jaxrotor.system.tune_baseline_controller`, tuned once per sweep), from the
operating schedule's steady rotor speed and pitch at its mean wind. Members run in chunks of
``chunk`` through one compiled ``lax.map`` (:func:`jaxrotor.sweeps.sweep`: the field and
the initial pitch are the swept inputs, the initial state is per member), so that the
sweep compiles once.

Per member, after the first ``transient`` s: the means of the electrical power, the rotor
speed and the pitch, and the 1 Hz damage-equivalent loads of the blade root moments and the
rotor torque and thrust (:func:`damage_equivalent_load`, Woehler exponents
:data:`WOEHLER_EXPONENTS`). Per bin: the seeds' means and scatter, and the DEL of the
seeds' mean damage rate; over the bins: the lifetime DELs weighted by the IEC wind class's
Rayleigh distribution (:func:`lifetime_damage_equivalent_load`) and the AEP of the mean
power curve (:func:`annual_energy_production`). A member that fails (the solver's status,
a non-finite channel) is recorded with its reason and left out of its bin's statistics.

??? cite "References"

    - IEC 61400-1 ed. 3 (2005), "Wind turbines - Part 1: Design requirements", Table 2
      (DLC 1.2: NTM, V_in < V_hub < V_out, fatigue) and 6.3.1.3 (the normal turbulence
      model).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import pickle
import tempfile
import time
import warnings
from pathlib import Path

import equinox as eqx
import jax
import numpy as np

from .. import _validate as check
from .._settings import Setting, setting, settings_of
from ..control import PitchSchedule
from ..errors import SimulationError
from ..system import (INDUCTION_SOLVERS, INFLOW_MODELS, REGION2_MODES, REGION3_MODES, WIND_ESTIMATORS, Case, OperatingSchedule, RotorSystem, RunStatus, Simulation, discon_controller, initial_state, system_from_case,
                      to_dataset, tune_baseline_controller)
from ..wind import PowerLawShear, SteadyWind, TurbulenceParams, generate_turbulence
from ._batch import sweep
from ._workers import claim_cores, describe
from ._fatigue import (IEC_MEAN_WIND_SPEED, annual_energy_production, damage_equivalent_load, damage_rate,
                       lifetime_damage_equivalent_load, wind_bin_weights, woehler_exponent)

#: the operating range of the bundled WindPACT 1.5 MW (Malcolm & Hansen, NREL/SR-500-32495,
#: 2006, table 2-1: cut-in 3 m/s, cut-out 25 m/s), the range of the wind bins
CUT_IN, CUT_OUT = 3.0, 25.0

#: the channels kept as time series (the dataset's ``member x Time`` variables)
SERIES = ("Wind1VelX", "RotSpeed", "GenPwr", "GenTq", "BldPitch1", "RotTorq", "RotThrust", "RootMyb1", "RootMyb2",
          "RootMyb3", "RootMxb1", "RootMxb2", "RootMxb3", "OoPDefl1", "IPDefl1")

#: the channels whose damage-equivalent loads are computed (kN m or kN: the channel's unit)
DEL_CHANNELS = ("RootMyb1", "RootMyb2", "RootMyb3", "RootMxb1", "RootMxb2", "RootMxb3", "RotTorq", "RotThrust")


#: ``(rtol, atol)`` of a load-case member's step control. 150 s class A runs at 5, 11 and
#: 24 m/s (``benchmarks/bench_tolerance.py``, the PI step control of
#: :data:`jaxrotor.system.STEP_PCOEFF`): the means and standard deviations of speed, power,
#: pitch and deflections within 0.1 % of a solve at 1e-5 / 1e-6 and the root moments' DELs
#: within 0.23 % (m = 10; 0.7 % with the earlier I control), with 44-51 % of the steps of
#: :func:`jaxrotor.system.simulate`'s default 1e-3 / 1e-4 (which is within 0.02 %).
LOAD_CASE_TOLERANCES = (1e-2, 1e-2)


@dataclasses.dataclass
class LoadCaseSettings:
    """The settings of a load-case sweep (``jaxrotor sweep`` flags), each declared once.

    Attributes:
        sources: where each value came from (setting name -> flag or argument), for messages.
    """

    wind: list = setting(list, "wind bins (hub-height mean speeds), start:stop:count or a comma list, within "
                               f"cut-in {CUT_IN:g} to cut-out {CUT_OUT:g} m/s", "m/s", "4:24:11", key="")
    seeds: int = setting(int, "turbulence seeds per wind bin and shear exponent", "", 2, minimum=1, maximum=10000,
                         key="")
    tmax: float = setting(float, "simulated time of each member", "s", 600.0, minimum=0.0, exclusive_minimum=True,
                          maximum=7200.0, key="")
    shear: list = setting(list, "power-law shear exponents, start:stop:count or a comma list", "", "0.2", key="")
    turbulence_class: str = setting(str, "IEC turbulence category of the normal turbulence model (none: steady "
                                         "wind with the shear, one member per bin and shear)", default="A",
                                    choices=("A+", "A", "B", "C", "none"), key="")
    wind_class: str = setting(str, "IEC wind class of the lifetime weighting and the AEP (Rayleigh, annual mean "
                                   "10, 8.5 or 7.5 m/s)", default="I", choices=tuple(IEC_MEAN_WIND_SPEED), key="")
    transient: float = setting(float, "initial time left out of every statistic and DEL", "s", 30.0, minimum=0.0,
                               key="")
    seed: int = setting(int, "seed of the first member's turbulence (member k: seed + k)", "", 1, minimum=0,
                        key="")
    chunk: int = setting(int, "members per compiled batch (lax.map)", "", 4, minimum=1, maximum=1024, key="")
    dt_save: float = setting(float, "output interval of the time series", "s", 0.05, minimum=0.0,
                             exclusive_minimum=True, maximum=1.0, key="")
    workers: int = setting(int, "worker processes of an embedded Dask LocalCluster (0: one per CPU; 1: this "
                                "process, without Dask)", "", 0, minimum=0, maximum=4096, key="")
    scheduler: str | None = setting(str, "address of a running Dask scheduler to run on instead "
                                         "(tcp://HOST:PORT)", metavar="ADDR", key="")
    pin_cores: bool = setting(bool, "each Dask worker process holds CPU cores of its own (one per worker thread, a "
                                    "lock file per core of the host) and runs its members there: XLA's thread pool "
                                    "is held to them (2 pinned workers 1.4 x the throughput of 2 unpinned ones on 2 "
                                    "cores); a worker that finds none free runs unpinned; --workers 1 (this "
                                    "process) is never pinned", default=True, key="")
    region3: str = setting(str, "the controller above rated: constant generator torque (torque) or constant power "
                                "(power, ROSCO's VS_ConstPower 1; a --discon file's VS_ConstPower decides for it)",
                           default="torque", choices=REGION3_MODES, key="")
    region2: str = setting(str, "the controller below rated: the torque law k w^2 (kw2) or ROSCO's TSR tracking on "
                                "the estimated wind, the power or the torque (tsr-wind, tsr-power, tsr-torque; a "
                                "--discon file's VS_ControlMode decides for it)", default="kw2", choices=REGION2_MODES,
                           key="")
    peak_shaving: float | None = setting(float, "peak shaving: the steady thrust capped at this fraction of its "
                                                "unshaved peak (ROSCO's PS_Mode 1, ps_percent; a --discon file's "
                                                "PS_Mode decides for it)", "", None, minimum=0.0,
                                         exclusive_minimum=True, maximum=1.0, metavar="FRACTION", key="")
    wind_estimator: str = setting(str, "the wind estimate of tsr-wind and peak shaving: the hub wind low-passed (hub, "
                                       "ROSCO's WE_Mode 0), immersion and invariance (immersion-invariance, "
                                       "WE_Mode 1) or ROSCO's extended Kalman filter (kalman, WE_Mode 2)", default="hub", choices=WIND_ESTIMATORS, key="")
    inflow_model: str = setting(str, "inflow: the steady BEMT at every evaluation (bemt, AeroDyn's quasi-steady "
                                     "BEM) or the generalized dynamic wake as AeroDyn 14 ran it (gdw: momentum swirl, "
                                     "the BEMT for a member whose mean wind is below 8 m/s; no root find above, "
                                     "about 6 x faster)", default="bemt",
                                choices=INFLOW_MODELS, flag_aliases=("--inflow",), key="")
    induction_solver: str = setting(str, "the BEMT's induction solve: Newton's method from a tabulated root (table, "
                                         "the bracket's root within 1e-10 rad in half the time) or the bracketed root "
                                         "find (bracket)", default="table", choices=INDUCTION_SOLVERS, key="")
    gdw_min_wind: float | None = setting(float, "with --inflow gdw: the BEMT for the members whose mean wind is "
                                                "below this (default: the rated wind speed: below rated the "
                                                "heavily loaded rotor's 10-state wake makes up to 6 % more power; "
                                                "8: AeroDyn 14's rule)", "m/s", None, minimum=0.0, key="")
    rtol: float = setting(float, "relative tolerance of the step control (the load-case default: statistics within "
                                 "0.1 % and DELs within 0.23 % of a 1e-5 solve, half the steps of simulate's 1e-3)", "",
                          LOAD_CASE_TOLERANCES[0], minimum=0.0, exclusive_minimum=True, maximum=0.1, key="")
    atol: float = setting(float, "absolute tolerance of the step control", "", LOAD_CASE_TOLERANCES[1], minimum=0.0,
                          exclusive_minimum=True, maximum=0.1, key="")
    discon: str | None = setting(str, "ROSCO DISCON.IN whose gains, filter and limits the controller takes "
                                      "instead of tuning", metavar="FILE", key="", existing_file=True)
    sources: dict = dataclasses.field(default_factory=dict, repr=False, compare=False)

    def source(self, name: str) -> str:
        """What the user typed for a setting (its flag), for messages."""
        return self.sources.get(name, f"sweep.{name}")

    def validate(self) -> LoadCaseSettings:
        """Check every setting.

        Returns:
            ``self``, canonical types.

        Raises:
            InputError: a value out of range, a wind bin outside cut-in..cut-out, a
                transient not shorter than the run (the message names the flag).
        """
        for s in settings_of(LoadCaseSettings):
            got = getattr(self, s.name)
            if s.type is list and isinstance(got, str):  # start:stop:count or a comma list
                got = s.parse_text(got, self.source(s.name))
            setattr(self, s.name, s.check(got, self.source(s.name)))
        self.wind = [float(v) for v in np.atleast_1d(self.wind)]
        self.shear = [float(v) for v in np.atleast_1d(self.shear)]
        for v in self.wind:
            if not CUT_IN <= v <= CUT_OUT:
                raise check.InputError(f"{self.source('wind')}: the wind bin {v:g} m/s is outside the turbine's "
                                       f"operating range, cut-in {CUT_IN:g} to cut-out {CUT_OUT:g} m/s")
        if len(set(self.wind)) != len(self.wind) or np.any(np.diff(self.wind) <= 0):
            raise check.InputError(f"{self.source('wind')}: the wind bins must increase, got {self.wind}")
        for a in self.shear:
            if not 0.0 <= a <= 1.0:
                raise check.InputError(f"{self.source('shear')}: a shear exponent must lie in [0, 1], got {a:g}")
        if self.turbulence_class == "none" and self.seeds != 1:
            raise check.InputError(f"{self.source('seeds')}: steady wind ({self.source('turbulence_class')} none) "
                                   f"has no seeds to vary: give 1, got {self.seeds}")
        if self.scheduler is not None and "workers" in self.sources:
            raise check.InputError(f"{self.source('workers')}: the workers are the scheduler's "
                                   f"({self.source('scheduler')} {self.scheduler}): give one of the two")
        for name, given, field in (("region3", self.region3 != "torque", "VS_ConstPower"),
                                   ("region2", self.region2 != "kw2", "VS_ControlMode"),
                                   ("peak_shaving", self.peak_shaving is not None, "PS_Mode"),
                                   ("wind_estimator", self.wind_estimator != "hub", "WE_Mode")):
            if self.discon is not None and name in self.sources and given:
                raise check.InputError(f"{self.source(name)} is not used with {self.source('discon')} (the file's "
                                       f"{field} decides)")
        if self.wind_estimator != "hub" and self.region2 != "tsr-wind" and self.peak_shaving is None:
            raise check.InputError(f"{self.source('wind_estimator')} is used by {self.source('region2')} tsr-wind and "
                                   f"{self.source('peak_shaving')} only (got {self.source('region2')} {self.region2} "
                                   "without peak shaving)")
        if self.gdw_min_wind is not None and self.inflow_model != "gdw":
            raise check.InputError(f"{self.source('gdw_min_wind')} applies to {self.source('inflow_model')} gdw only "
                                   f"(got {self.inflow_model!r})")
        if self.transient >= self.tmax:
            raise check.InputError(f"{self.source('transient')}: the transient {self.transient:g} s must be shorter "
                                   f"than the run ({self.source('tmax')} {self.tmax:g} s)")
        return self


def load_case_settings() -> tuple[Setting, ...]:
    """The declarations of every :class:`LoadCaseSettings` setting (the CLI's flags)."""
    return settings_of(LoadCaseSettings)


@dataclasses.dataclass
class Member:
    """One member of the sweep: its mean wind speed (m/s), shear exponent and seed."""

    wind: float
    shear: float
    seed: int


def members(settings: LoadCaseSettings) -> list[Member]:
    """The members, bin by bin, then shear, then seed (member ``k`` has seed ``seed + k``)."""
    combos = [(v, a, j) for v in settings.wind for a in settings.shear for j in range(settings.seeds)]
    return [Member(float(v), float(a), settings.seed + k) for k, (v, a, _) in enumerate(combos)]


def _progress(progress, text: str) -> None:
    if progress is not None:
        progress(text)


def run_load_cases(turbine, settings: LoadCaseSettings, *, progress=None, store=None):
    """Run a load-case sweep (module docstring) in this process or on Dask workers.

    Engines: ``settings.scheduler`` set: the Dask cluster of that scheduler; else
    ``settings.workers`` worker processes of an embedded ``distributed.LocalCluster`` (0:
    one per CPU this process may use); one worker: this process, without Dask. A task is
    a chunk of members (one compiled ``lax.map``); the workers share a persistent JAX
    compilation cache, so the sweep compiles about once. A task that raises (or whose
    worker dies more often than Dask retries) records its members as failed with the
    reason; the others go on.

    Args:
        turbine: the turbine (:func:`jaxrotor.windpact15` or a deck).
        settings: the sweep's settings (validated here).
        progress: ``progress(text)`` is called on each stage and each finished chunk
            (``print`` on the command line); None: silent.
        store: a directory for the finished chunks (``jaxrotor sweep``: ``OUT/members``):
            a sweep started again with the same settings and store skips them (resumes).

    Returns:
        An ``xarray.Dataset`` with dimensions ``member`` and ``Time``: the channels of
        :data:`SERIES` per member (OpenFAST units), the coordinates ``wind_speed`` (m/s),
        ``shear_exponent`` and ``seed`` of every member, the per-member statistics
        (``power_kW_mean``, ``rotor_speed_rpm_mean``, ``pitch_deg_mean``, ``<channel>_DEL``
        for :data:`DEL_CHANNELS`, ``solver_steps`` and ``solver_rejected_steps``: the
        integrator's steps tried and rejected, ``status`` and ``message``) and the timings in its
        attributes (``compile_s``, ``wall_s``, ``simulated_s``, ``throughput``: simulated
        s per wall s of the chunks run warm, over the workers).

    Raises:
        InputError: a bad setting (the message names the flag), an unreachable scheduler,
            a store holding another sweep.
    """
    settings.validate()
    t_start = time.perf_counter()
    todo = members(settings)
    chunks = [list(range(lo, min(lo + settings.chunk, len(todo)))) for lo in range(0, len(todo), settings.chunk)]
    done = _resume(store, settings, turbine, progress)
    engine = _engine(settings, progress)  # an unreachable scheduler is said before any work
    tuning = None if store is None else os.path.join(store, "controller.pkl")
    stored = tuning is not None and os.path.exists(tuning)
    _progress(progress, f"sweep: {len(todo)} members ({len(settings.wind)} wind bins x {len(settings.shear)} shear x "
                        f"{settings.seeds} seeds) in {len(chunks)} chunks, {settings.tmax:g} s each; "
                        + ("the stored sweep's controller" if stored else "tuning the baseline controller"))
    if stored:  # the same settings and turbine (the store's fingerprint): the same tuning
        with open(tuning, "rb") as fh:
            controller, schedule = pickle.load(fh)
    else:
        controller, schedule = tune_baseline_controller(_base_system(turbine, settings),
                                                        constant_power=settings.region3 == "power",
                                                        region2=settings.region2, peak_shaving=settings.peak_shaving,
                                                        wind_estimator=settings.wind_estimator)
        if settings.discon is not None:  # the schedule stays the rotor's: the starting pitches
            controller = discon_controller(settings.discon, controller, settings.source("discon"))
        if tuning is not None:
            with open(tuning, "wb") as fh:
                pickle.dump((controller, schedule), fh)
    pending = [c for c in chunks if c[0] not in done]
    cache = os.path.join(tempfile.gettempdir(), "jaxrotor-xla-cache")
    results = dict(done)

    def finished(lo, out):
        results[lo] = out
        if store is not None:
            with open(os.path.join(store, f"chunk_{lo:06d}.pkl"), "wb") as fh:
                pickle.dump(out, fh)
        n_done = sum(len(r["rows"]) for r in results.values())
        _progress(progress, f"  members {n_done}/{len(todo)} done (chunk of members {lo + 1}-"
                            f"{lo + len(out['rows'])}: {out['seconds']:.1f} s on {out['worker']}"
                            f"{', with compilation' if out['first'] else ''}; "
                            f"{sum(r['status'] != 'ok' for r in out['rows'])} failed)")

    workers = _run(engine, pending, turbine, settings, controller, schedule, cache, finished)
    _progress(progress, "assembling the dataset")
    rows = [row for lo in sorted(results) for row in results[lo]["rows"]]
    ds = _dataset(rows, todo)
    warm = [r for r in results.values() if not r["first"] and r["lo"] not in done]
    first = [r for r in results.values() if r["first"] and r["lo"] not in done]
    per_worker = (settings.tmax * sum(len(r["rows"]) for r in warm) / sum(r["seconds"] for r in warm)
                  if warm else float("nan"))
    ds.attrs.update(dict(
        members=len(todo), failed=int(sum(r["status"] != "ok" for r in rows)), tmax_s=settings.tmax,
        transient_s=settings.transient, turbulence_class=settings.turbulence_class, wind_class=settings.wind_class,
        chunk=settings.chunk, workers=workers, pin_cores=int(settings.pin_cores),
        worker_placement="; ".join(sorted({r["worker"] for r in results.values()
                                       if r["lo"] not in done and r["worker"] != "-"})),
        resumed_members=sum(len(r["rows"]) for r in done.values()),
        wall_s=time.perf_counter() - t_start, compile_s=max((r["seconds"] for r in first), default=0.0),
        simulated_s=settings.tmax * len(todo), throughput=per_worker * workers,
        throughput_per_worker=per_worker, controller="baseline", inflow_model=settings.inflow_model,
        **({"gdw_min_wind_speed": gdw_min_wind(settings, schedule)} if settings.inflow_model == "gdw" else {}),
        rated_wind_speed=float(schedule.rated_wind_speed),
        cp_max=float(schedule.cp_max), tsr_opt=float(schedule.tsr_opt)))
    return ds


#: the GDW's tangential induction in the load cases (``--inflow gdw``): momentum theory, as
#: AeroDyn 14 (``jaxrotor simulate --inflow gdw --gdw-swirl momentum --gdw-min-wind W``, W the
#: sweep's ``gdw_min_wind_speed`` attribute, runs a member alone)
LOAD_CASE_GDW_SWIRL = "momentum"


def gdw_min_wind(settings: LoadCaseSettings, schedule: OperatingSchedule) -> float:
    """The load cases' GDW threshold, m/s: ``settings.gdw_min_wind``, by default the
    schedule's rated wind speed (the members below it run the BEMT)."""
    return float(schedule.rated_wind_speed) if settings.gdw_min_wind is None else float(settings.gdw_min_wind)


def _base_system(turbine, settings: LoadCaseSettings, min_wind: float = 8.0) -> RotorSystem:
    gdw = dict(gdw_swirl=LOAD_CASE_GDW_SWIRL, gdw_min_wind=min_wind) if settings.inflow_model == "gdw" else {}
    return system_from_case(Case(wind_speed=settings.wind[0], t_final=settings.tmax, dt_save=settings.dt_save,
                                 inflow_model=settings.inflow_model, induction_solver=settings.induction_solver, **gdw),
                            turbine)[0]


def _fingerprint(settings: LoadCaseSettings, turbine) -> dict:
    """What makes two sweeps the same (not where they run): the settings, the DISCON.IN's
    content and the turbine's (a hash of its arrays and structure)."""
    placement = ("sources", "workers", "scheduler", "pin_cores")
    out = {k: v for k, v in dataclasses.asdict(settings).items() if k not in placement}
    if settings.discon is not None:  # the file's content, not only its name
        out["discon"] = hashlib.sha256(Path(settings.discon).read_bytes()).hexdigest()
    leaves, treedef = jax.tree_util.tree_flatten(turbine)
    h = hashlib.sha256(str(treedef).encode())
    for leaf in leaves:
        h.update(np.ascontiguousarray(np.asarray(leaf)).tobytes())
    out["turbine"] = h.hexdigest()
    return out


def _resume(store, settings: LoadCaseSettings, turbine, progress) -> dict:
    """The chunks a store already holds for these settings and turbine (lo -> result)."""
    if store is None:
        return {}
    os.makedirs(store, exist_ok=True)
    meta = os.path.join(store, "sweep.json")
    want = _fingerprint(settings, turbine)
    if os.path.exists(meta):
        with open(meta) as fh:
            have = json.load(fh)
        if have != json.loads(json.dumps(want)):
            diff = sorted(k for k in set(have) | set(want) if have.get(k) != json.loads(json.dumps(want)).get(k))
            raise check.InputError(f"{store}: holds the chunks of another sweep (settings differ in: "
                                   f"{', '.join(diff)}); remove it or write to another --out")
    with open(meta, "w") as fh:
        json.dump(want, fh)
    done = {}
    for name in sorted(os.listdir(store)):
        if name.startswith("chunk_") and name.endswith(".pkl"):
            with open(os.path.join(store, name), "rb") as fh:
                out = pickle.load(fh)
            done[out["lo"]] = out
    if done:
        _progress(progress, f"resuming: {sum(len(r['rows']) for r in done.values())} members already done in {store}")
    return done


WORKER_ON_ERROR = "nan"
"""``EQX_ON_ERROR`` of the embedded cluster's worker processes (:func:`run_load_cases`): an
``equinox.error_if`` check compiles to a host callback in the default ``raise`` mode, and
JAX does not store a program with host callbacks in its persistent compilation cache; with
``nan`` the members' compiled solve is stored and shared by the workers. Workers of a
user's own scheduler share it when started with ``EQX_ON_ERROR=nan`` in their
environment."""


def _engine(settings: LoadCaseSettings, progress):
    """``(client, cluster)`` of the Dask engine of the settings, or None for this process."""
    if settings.scheduler is None and _n_workers(settings) == 1:
        return None
    from distributed import Client, LocalCluster

    if settings.scheduler is not None:
        try:
            client = Client(settings.scheduler, timeout=CONNECT_TIMEOUT_S)
        except ValueError as err:  # a malformed address
            raise check.InputError(f"{settings.source('scheduler')}: not a Dask scheduler address (tcp://HOST:PORT), "
                                   f"got {settings.scheduler!r} ({err})") from None
        except (OSError, TimeoutError) as err:
            raise check.InputError(f"{settings.source('scheduler')}: cannot reach the Dask scheduler "
                                   f"{settings.scheduler!r} within {CONNECT_TIMEOUT_S:g} s ({type(err).__name__}: "
                                   f"{err})") from None
        cluster = None
    else:
        _progress(progress, f"starting a Dask LocalCluster of {_n_workers(settings)} worker processes")
        # EQX_ON_ERROR=nan: a check inside a member's compiled solve makes NaN (the member fails
        # with its cause) instead of a host callback, which JAX never writes to the shared
        # persistent compilation cache: so a worker that starts later loads the compilation
        cluster = LocalCluster(n_workers=_n_workers(settings), threads_per_worker=1, processes=True,
                               dashboard_address=None, env={"EQX_ON_ERROR": WORKER_ON_ERROR})
        client = Client(cluster)
    _progress(progress, f"Dask: {max(len(client.scheduler_info()['workers']), 1)} workers at "
                        f"{client.scheduler.address}")
    return client, cluster


def _run(engine, chunks, turbine, settings, controller, schedule, cache, finished) -> int:
    """Run the chunks on the engine (None: this process); ``finished(lo, result)`` as each
    ends. Returns the number of workers used."""
    if engine is None:  # this process: never pinned (its XLA pool may use the idle cores: jaxrotor.sweeps._workers)
        for idx in chunks:
            finished(idx[0], run_chunk(turbine, settings, controller, schedule, idx, cache))
        return 1
    from distributed import as_completed

    client, cluster = engine
    try:
        n = max(len(client.scheduler_info()["workers"]), 1)
        futures = {client.submit(run_chunk, turbine, settings, controller, schedule, idx, cache, settings.pin_cores,
                                 pure=False): idx
                   for idx in chunks}
        for fut in as_completed(futures):
            idx = futures[fut]
            try:
                out = fut.result()
            except Exception as err:  # noqa: BLE001 - a task's failure is its members' reason
                out = _failed_chunk(idx, f"the task failed: {type(err).__name__}: {err}")
            finished(idx[0], out)
        return n
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _n_workers(settings: LoadCaseSettings) -> int:
    if settings.workers:
        return settings.workers
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def _failed_chunk(idx, reason: str) -> dict:
    return {"lo": idx[0], "rows": [_failed_row(k, reason) for k in idx], "seconds": 0.0, "first": False,
            "worker": "-"}


def _failed_row(k: int, reason: str) -> dict:
    return {"member": k, "series": None, "time": None, "units": None, "stats": {}, "status": "failed",
            "message": reason}


#: the seconds the first chunk of each compiled shape took in this process (with compilation)
_COMPILED: dict = {}


def run_chunk(turbine, settings: LoadCaseSettings, controller, schedule, idx, cache_dir: str | None = None,
              pin: bool = False) -> dict:
    """Run one chunk of members (a task of the sweep; on a worker or in this process).

    Args:
        turbine: the turbine.
        settings: the sweep's settings.
        controller: the tuned :class:`jaxrotor.control.BaselineController`.
        schedule: its :class:`jaxrotor.system.OperatingSchedule`.
        idx: the members' indices (0-based, consecutive).
        cache_dir: a persistent JAX compilation cache shared with the other workers.
        pin: claim free cores of this host for this process (a Dask worker: one per worker
            thread) for the rest of its life and pin its threads to them
            (:func:`jaxrotor.sweeps.claim_cores`) before running.

    Returns:
        ``{"lo", "rows", "seconds", "first", "worker"}``: the first member's index, one
        result per member (channels, statistics, status, message), the chunk's wall time,
        whether it compiled, and the process that ran it.
    """
    cores = claim_cores(_worker_threads()) if pin else None
    if cache_dir is not None and jax.config.jax_compilation_cache_dir is None:
        jax.config.update("jax_compilation_cache_dir", cache_dir)
    todo = members(settings)
    system = dataclasses.replace(_base_system(turbine, settings, gdw_min_wind(settings, schedule)),
                                 controller=controller)
    rotor = turbine.rotor
    rated_rotor_speed = float(controller.torque.rated_generator_speed) / float(turbine.drivetrain.gearbox_ratio)
    hub = float(rotor.hub_height)
    if settings.turbulence_class == "none":
        def wind_of(m):  # (with exponent 0 too: one pytree structure for every member)
            return PowerLawShear(SteadyWind(m.wind), hub_height=hub, exponent=m.shear)
    else:
        def wind_of(m):
            return _make_field(TurbulenceParams(m.wind, hub_height=hub, shear_exponent=m.shear,
                                                turbulence_class=settings.turbulence_class,
                                                duration=settings.tmax + 10.0), jax.random.key(m.seed))
    fields = [wind_of(todo[k]) for k in idx]
    pitches = [PitchSchedule.constant(schedule.pitch_at(todo[k].wind)) for k in idx]
    speeds = [min(rated_rotor_speed, schedule.tsr_opt * todo[k].wind / float(rotor.tip_radius)) for k in idx]
    stack = lambda xs: jax.tree_util.tree_map(lambda *a: np.stack(a), *xs)  # noqa: E731
    values = (stack(fields), stack(pitches))
    y0s = stack([initial_state(_with_inputs(system, f, p), w) for f, p, w in zip(fields, pitches, speeds)])
    if len(idx) < settings.chunk:  # pad the last chunk with its first member: one compiled shape
        pad = settings.chunk - len(idx)
        values, y0s = (jax.tree_util.tree_map(lambda a: np.concatenate([a, np.repeat(a[:1], pad, 0)]), t)
                       for t in (values, y0s))
    t0 = time.perf_counter()
    batch = sweep(system, y0s, values, settings.tmax, where=_member_inputs, y0_batched=True, rtol=settings.rtol,
                  atol=settings.atol,
                  dt_save=settings.dt_save)
    jax.block_until_ready(batch.ts)
    seconds = time.perf_counter() - t0
    shape = (settings.tmax, settings.chunk, settings.dt_save, settings.turbulence_class == "none",
             settings.inflow_model, settings.induction_solver)
    first = shape not in _COMPILED
    _COMPILED.setdefault(shape, seconds)
    rows = []
    for j, k in enumerate(idx):
        sim = jax.tree_util.tree_map(lambda a: a[j], batch)
        rows.append({"member": k, **_member_result(_with_inputs(system, fields[j], pitches[j]), sim, settings)})
    return {"lo": idx[0], "rows": rows, "seconds": seconds, "first": first,
            "worker": f"pid {os.getpid()}" + (f", {describe(cores)}" if pin else "")}


def _worker_threads() -> int:
    """The threads of the Dask worker running this task (1 outside a worker)."""
    try:
        from distributed import get_worker

        worker = get_worker()
    except (ImportError, ValueError):
        return 1
    return max(int(getattr(getattr(worker, "state", worker), "nthreads", 1) or 1), 1)


_make_field = jax.jit(generate_turbulence)


def _member_inputs(system: RotorSystem):
    """What differs between the members: the wind and the pitch schedule (one function, so
    that every chunk reuses the compilation: ``sweep``'s ``where`` is static)."""
    return system.wind, system.pitch

#: how long a sweep waits for a Dask scheduler, s
CONNECT_TIMEOUT_S = 10.0


def _dataset(rows, todo):
    """The sweep's dataset from every member's result (a failed member: NaN channels)."""
    import xarray as xr

    good = next((r for r in rows if r["series"] is not None), None)
    if good is None:
        raise SimulationError("sweep: every member failed: " + rows[0]["message"])
    nt = len(good["time"])
    series = {name: np.stack([r["series"][name] if r["series"] is not None else np.full(nt, np.nan) for r in rows])
              for name in SERIES}
    ds = xr.Dataset(
        {name: (("member", "Time"), series[name], {"units": good["units"][name]}) for name in SERIES},
        coords={"member": np.arange(1, len(todo) + 1), "Time": good["time"],
                "wind_speed": ("member", [m.wind for m in todo], {"units": "m/s"}),
                "shear_exponent": ("member", [m.shear for m in todo]),
                "seed": ("member", [m.seed for m in todo])})
    for key in good["stats"]:
        ds[key] = ("member", np.array([r["stats"].get(key, np.nan) for r in rows]))
    ds["status"] = ("member", [r["status"] for r in rows])
    ds["message"] = ("member", [r["message"] for r in rows])
    return ds


def _with_inputs(system: RotorSystem, wind, pitch) -> RotorSystem:
    """The system with another wind field and pitch schedule."""
    return eqx.tree_at(lambda s: (s.wind, s.pitch), system, (wind, pitch))


def _member_result(system: RotorSystem, sim: Simulation, settings: LoadCaseSettings) -> dict:
    """One member's channels, statistics and DELs after the transient."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the validity monitors of each member: in its message
        ds = to_dataset(system, sim)
    t = ds.Time.values
    keep = t >= settings.transient - 1e-9
    duration = float(t[keep][-1] - t[keep][0]) if keep.sum() > 1 else 0.0
    ok = int(sim.status) == int(RunStatus.successful)
    message = sim.messages()[0] if hasattr(sim, "messages") else ""
    stats = {}
    series = {name: ds[name].values for name in SERIES}
    finite = all(np.all(np.isfinite(series[n][keep])) for n in SERIES)
    if ok and not finite:
        ok, message = False, "a channel is not finite after the transient"
    stats["power_kW_mean"] = float(np.mean(series["GenPwr"][keep])) if ok else np.nan
    stats["rotor_speed_rpm_mean"] = float(np.mean(series["RotSpeed"][keep])) if ok else np.nan
    stats["pitch_deg_mean"] = float(np.mean(series["BldPitch1"][keep])) if ok else np.nan
    # the step control's work (whether or not the member succeeded): what its time went on
    stats["solver_steps"] = int(np.asarray(sim.stats["num_steps"]))
    stats["solver_rejected_steps"] = int(np.asarray(sim.stats["num_rejected_steps"]))
    for name in DEL_CHANNELS:
        m = woehler_exponent(name)
        y = series[name][keep]
        stats[f"{name}_damage_rate"] = damage_rate(y, duration, m) if ok else np.nan
        stats[f"{name}_DEL"] = damage_equivalent_load(y, duration, m) if ok else np.nan
    return dict(series=series, units={n: ds[n].attrs.get("units", "") for n in SERIES}, time=t, stats=stats,
                status="ok" if ok else "failed", message=message)


def bin_table(ds, wind_class: str | None = None) -> list[dict]:
    """Per wind bin (and shear exponent): the seeds' statistics of a sweep's dataset.

    Args:
        ds: :func:`run_load_cases`'s dataset.
        wind_class: the IEC class of the bins' weights (default: the sweep's).

    Returns:
        One dict per bin and shear: ``wind``, ``shear``, ``members``, ``failed``,
        ``power_kW_mean`` and ``power_kW_std`` (over seeds), ``rotor_speed_rpm_mean``,
        ``pitch_deg_mean``, ``<channel>_DEL`` (of the seeds' mean damage rate, the
        channel's unit: kN m, kN), and ``weight`` (the bin's lifetime share).
    """
    wind_class = ds.attrs["wind_class"] if wind_class is None else wind_class
    winds = np.unique(ds.wind_speed.values)
    weights = dict(zip(winds, wind_bin_weights(winds, IEC_MEAN_WIND_SPEED[wind_class])))
    rows = []
    for v in winds:
        for a in np.unique(ds.shear_exponent.values):
            sel = (ds.wind_speed.values == v) & (ds.shear_exponent.values == a)
            good = sel & (ds.status.values == "ok")
            row = dict(wind=float(v), shear=float(a), members=int(sel.sum()), failed=int(sel.sum() - good.sum()),
                       weight=float(weights[v]))
            for key in ("power_kW", "rotor_speed_rpm", "pitch_deg"):
                vals = ds[f"{key}_mean"].values[good]
                row[f"{key}_mean"] = float(np.mean(vals)) if vals.size else np.nan
                if key == "power_kW":
                    row["power_kW_std"] = float(np.std(vals)) if vals.size else np.nan
            for name in DEL_CHANNELS:
                rates = ds[f"{name}_damage_rate"].values[good]
                m = woehler_exponent(name)
                row[f"{name}_DEL"] = float(np.mean(rates) ** (1.0 / m)) if rates.size else np.nan
            rows.append(row)
    return rows


def lifetime_summary(ds, wind_class: str | None = None) -> dict:
    """Over the bins (the first shear exponent's): the lifetime DELs and the AEP.

    Args:
        ds: :func:`run_load_cases`'s dataset.
        wind_class: the IEC class (default: the sweep's).

    Returns:
        ``{"aep_MWh": ..., "lifetime_DEL": {channel: DEL}, "wind_class": ...,
        "mean_wind_speed": ...}`` (the 1 Hz lifetime DELs, the channels' units).
    """
    wind_class = ds.attrs["wind_class"] if wind_class is None else wind_class
    vave = IEC_MEAN_WIND_SPEED[wind_class]
    a0 = float(np.unique(ds.shear_exponent.values)[0])
    rows = [r for r in bin_table(ds, wind_class) if r["shear"] == a0]
    winds = np.array([r["wind"] for r in rows])
    weights = wind_bin_weights(winds, vave)
    out = {"wind_class": wind_class, "mean_wind_speed": vave, "shear": a0, "lifetime_DEL": {}}
    power = np.array([r["power_kW_mean"] for r in rows])
    out["aep_MWh"] = (annual_energy_production(winds, power * 1e3, vave) / 1e6 if np.all(np.isfinite(power))
                      else None)
    for name in DEL_CHANNELS:
        sel = (ds.shear_exponent.values == a0) & (ds.status.values == "ok")
        rates = [ds[f"{name}_damage_rate"].values[sel & (ds.wind_speed.values == v)] for v in winds]
        j = max(len(r) for r in rates)
        table = np.full((len(winds), j), np.nan)
        for i, r in enumerate(rates):
            table[i, :len(r)] = r
        try:
            out["lifetime_DEL"][name] = lifetime_damage_equivalent_load(table, weights, woehler_exponent(name))
        except check.InputError:  # a bin whose every member failed
            out["lifetime_DEL"][name] = None
    return out
