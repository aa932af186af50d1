"""Simulation outputs: channels with OpenFAST names and units, as an ``xarray.Dataset``;
netCDF files; the energy balance (thesis ch. 4.2.1); summary statistics.

Channels (OpenFAST names where OpenFAST has the channel):
``Time`` [s], ``Azimuth`` [deg], ``RotSpeed`` [rpm], ``BldPitch1..3`` [deg],
``OoPDefl1..3`` / ``IPDefl1..3`` [m] (blade tip deflection out of plane, downwind, and in
plane; ``IPDefl`` is positive *against* the rotation, as ElastoDyn's ``yc`` axis),
``RootMxb1..3`` / ``RootMyb1..3`` [kN m] (blade root edgewise and flapwise bending moments
by force summation, about ElastoDyn's pitched $x_b$ / $y_b$ axes: ``RootMyb`` positive for
downwind loads, ``RootMxb`` for edgewise loads towards the leading edge;
:func:`jaxrotor.structure.root_moments`),
``RotTorq`` [kN m] and ``RotThrust`` [kN] (aerodynamic), ``GenSpeed`` [rpm],
``GenTq`` [kN m], ``GenPwr`` [kW] (electrical), ``Wind1VelX`` / ``Wind1VelY`` /
``Wind1VelZ`` [m/s] (hub-height wind: downwind, lateral to the left looking downwind, up);
with a DC generator (:class:`jaxrotor.control.DCGenerator`) ``GenVolt`` [V] and
``GenCurr`` [A], and ``GenPwr`` is its $V I$ (else the shaft power times ``GenEff``);
per blade ``B1AeroTorq`` [kN m], ``B1AeroThrust`` [kN] (no OpenFAST equivalent); per
element ``AB1N001Alpha`` [deg], ``AB1N001AxInd`` [-], ``AB1N001TnInd`` [-]; energy balance
``EnergyMech``, ``WorkExt``, ``EnergyDiss``, ``EnergyResid`` [J].

After a blade break (:class:`jaxrotor.structure.BrokenBlade`) the broken blade's tip
deflections are those of its new tip, the per-element channels of the sections it lost are
NaN (they no longer exist), and the attributes ``break_blade`` (1-based), ``break_node``,
``break_time_s``, ``break_tip_radius_m`` and ``energy_lost_at_break_J`` describe it.

??? cite "References"

    - D. Ju, "Modeling of a Wind Turbine Rotor-Blade System and its Applications", PhD
      thesis, University of Calgary, 2017, doi:10.11575/PRISM/26945 (ch. 4.2.1: the energy
      balance).
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ..errors import ValidityWarning
from ..structure import energies
from ._integrate import Simulation, break_state
from ._rotor_system import RotorSystem, after_break, before_break, blade_pitch, prepare

_RPM = 30.0 / np.pi

VALIDITY_LIMITS = {"tip_deflection_ratio": 0.10, "tip_mach": 0.3, "rotor_speed_ratio": 1.25}
r"""Validity limits of the model (:func:`validity`).

Tip deflection over blade length (linear beams on the undeflected geometry: the neglected
geometric nonlinearity, of relative size $(w/L)^2$, and the unmodelled shortening and load
follower effects grow past ~10 %), tip Mach number (the polars are incompressible data:
compressibility corrections exceed ~5 % above Mach 0.3, Prandtl-Glauert), and rotor speed
over rated (overspeed; IEC 61400-1 protection systems typically trip at 1.1-1.25 x rated).
"""


@eqx.filter_jit
def _mechanical_energy(system: RotorSystem, q, qdot, azimuth, rotor_speed, pitch):
    """The mechanical energy at each of n states (:func:`jaxrotor.structure.energies`), J,
    shape (n,): one compiled evaluation, not an eager op per array operation."""
    structure = prepare(system).structure  # with the drivetrain inertia
    return jax.vmap(lambda *a: energies(structure, *a)["total"])(q, qdot, azimuth, rotor_speed, pitch)


def energy_balance(system: RotorSystem, sim: Simulation) -> dict[str, np.ndarray]:
    r"""Energy bookkeeping along the run.

    The residual $E - E(t_0) - W + D$ ($E$ the mechanical energy, $W$ the work of the loads,
    $D$ the dissipated energy) is zero for an exact solution (the conservation check of
    thesis Fig. 4.3). After a blade break the lost part's energy $E_{lost}$ (kinetic,
    strain and gravitational, at the break) is added back: $E - E(t_0) - W + D + E_{lost}$. With the rotor-elastic coupling off (the thesis' comparisons with
    FAST) the equations are not derived from one Lagrangian and the residual measures that
    modelling inconsistency as well as integration error.

    Args:
        system: the system that was integrated.
        sim: its :class:`Simulation`.

    Returns:
        A dict of arrays, J, each shape (n,): ``mechanical`` = kinetic + strain +
        gravitational energy of rotor, drivetrain and blades
        (:func:`jaxrotor.structure.energies`), ``work`` = work of the aerodynamic and
        generator loads since $t_0$, ``dissipated`` = energy dissipated by structural
        damping since $t_0$, ``lost`` = the mechanical energy a broken blade's lost part
        took away at the break (zero before it and without a break), and ``residual``
        (with ``lost`` added back).
    """
    st = sim.states
    mechanical = _mechanical_energy
    args = (st.q, st.qdot, st.azimuth, st.rotor_speed, sim.loads.pitch)
    work = np.asarray(st.work)
    diss = np.asarray(st.dissipation)
    brk = system.blade_break
    if brk is None or sim.y_break is None:  # no break during the run
        seg = system if brk is None else (after_break(system) if brk.fault.time <= float(sim.ts[0])
                                          else before_break(system))
        e = np.asarray(mechanical(seg, *args))
        return dict(mechanical=e, work=work, dissipated=diss, residual=e - e[0] - work + diss,
                    lost=np.zeros_like(e))
    # a blade break: the energy of the lost part leaves the system at the break
    after = np.asarray(sim.ts) > brk.fault.time
    n = int(np.sum(~after))  # the save times up to the break, then those after it
    e = np.concatenate([np.asarray(mechanical(before_break(system), *(a[:n] for a in args))),
                        np.asarray(mechanical(after_break(system), *(a[n:] for a in args)))])
    yb = sim.y_break
    one = lambda a: jnp.asarray(a)[None]
    pitch_b = blade_pitch(system, jnp.asarray(brk.fault.time), yb)
    e_before = mechanical(before_break(system), one(yb.q), one(yb.qdot), one(yb.azimuth), one(yb.rotor_speed),
                          one(pitch_b))[0]
    ya = break_state(system, yb)
    e_after = mechanical(after_break(system), one(ya.q), one(ya.qdot), one(ya.azimuth), one(ya.rotor_speed),
                         one(pitch_b))[0]
    lost = np.where(after, float(e_before - e_after), 0.0)
    return dict(mechanical=e, work=work, dissipated=diss, residual=e - e[0] - work + diss + lost, lost=lost)


def to_dataset(system: RotorSystem, sim: Simulation, attrs: dict | None = None):
    """The run as an ``xarray.Dataset`` on dimension ``Time`` (the channels of the module
    docstring).

    Args:
        system: the system that was integrated.
        sim: its :class:`Simulation`.
        attrs: extra dataset attributes (non-scalar values are stored as text).

    Returns:
        The dataset, with the run's status and its :func:`validity` monitors as attributes
        (``validity_*``).

    Warns:
        ValidityWarning: each exceeded validity limit
            (:class:`jaxrotor.errors.ValidityWarning`).
    """
    import xarray as xr

    ld, st = sim.loads, sim.states
    nb = system.n_blades
    t = np.asarray(sim.ts)
    data: dict[str, tuple] = {}

    def add(name, values, units, long_name):
        data[name] = ("Time", np.array(values, float), {"units": units, "long_name": long_name})

    add("Azimuth", np.mod(np.degrees(np.asarray(st.azimuth)), 360.0), "deg", "rotor azimuth (blade 1 up at 0)")
    add("RotSpeed", np.asarray(st.rotor_speed) * _RPM, "rpm", "rotor speed")
    pitch = np.degrees(np.asarray(ld.pitch))  # (n,) collective, or (n, B) with blade offsets
    for j in range(nb):
        add(f"BldPitch{j + 1}", pitch[:, j] if pitch.ndim == 2 else pitch, "deg", f"blade {j + 1} pitch")
    for j in range(nb):
        add(f"OoPDefl{j + 1}", np.asarray(ld.tip_oop)[:, j], "m", f"blade {j + 1} out-of-plane tip deflection")
        add(f"IPDefl{j + 1}", -np.asarray(ld.tip_ip)[:, j], "m",
            f"blade {j + 1} in-plane tip deflection (positive against the rotation)")
    for j in range(nb):
        add(f"RootMxb{j + 1}", np.asarray(ld.root_edge_moment)[:, j] / 1e3, "kN m",
            f"blade {j + 1} edgewise root bending moment (about xb: positive towards the leading edge)")
        add(f"RootMyb{j + 1}", np.asarray(ld.root_flap_moment)[:, j] / 1e3, "kN m",
            f"blade {j + 1} flapwise root bending moment (about yb: positive downwind)")
    add("RotTorq", np.asarray(ld.blade_torque).sum(-1) / 1e3, "kN m", "rotor aerodynamic torque")
    add("RotThrust", np.asarray(ld.blade_thrust).sum(-1) / 1e3, "kN", "rotor aerodynamic thrust")
    for j in range(nb):
        add(f"B{j + 1}AeroTorq", np.asarray(ld.blade_torque)[:, j] / 1e3, "kN m", f"blade {j + 1} aerodynamic torque")
        add(f"B{j + 1}AeroThrust", np.asarray(ld.blade_thrust)[:, j] / 1e3, "kN", f"blade {j + 1} aerodynamic thrust")
    eff = system.turbine.controller.generator_efficiency if system.turbine.controller is not None else 1.0
    add("GenSpeed", np.asarray(ld.generator_speed) * _RPM, "rpm", "generator speed")
    add("GenTq", np.asarray(ld.generator_torque) / 1e3, "kN m", "generator torque (high-speed shaft)")
    if ld.generator_voltage is None:
        add("GenPwr", np.asarray(ld.generator_torque * ld.generator_speed) * float(eff) / 1e3, "kW",
            "electrical generator power")
    else:
        volt, curr = np.asarray(ld.generator_voltage), np.asarray(ld.generator_current)
        add("GenPwr", volt * curr / 1e3, "kW", "electrical generator power (DC generator V I)")
        add("GenVolt", volt, "V", "DC generator terminal voltage")
        add("GenCurr", curr, "A", "DC generator armature current")
    hub = jax.vmap(lambda tt: jnp.stack(system.wind.velocity_uvw(tt, 0.0, system.turbine.rotor.hub_height)))(sim.ts)
    hub = np.asarray(hub)
    add("Wind1VelX", hub[:, 0], "m/s", "hub-height longitudinal wind (downwind)")
    add("Wind1VelY", hub[:, 1], "m/s", "hub-height lateral wind (to the left looking downwind)")
    add("Wind1VelZ", hub[:, 2], "m/s", "hub-height vertical wind (up)")
    alpha, ax, tn = (np.asarray(v) for v in (ld.angle_of_attack, ld.axial_induction, ld.tangential_induction))
    for j in range(nb):
        for i in range(alpha.shape[-1]):
            tag = f"AB{j + 1}N{i + 1:03d}"
            add(f"{tag}Alpha", np.degrees(alpha[:, j, i]), "deg", f"angle of attack, blade {j + 1} node {i + 1}")
            add(f"{tag}AxInd", ax[:, j, i], "-", f"axial induction, blade {j + 1} node {i + 1}")
            add(f"{tag}TnInd", tn[:, j, i], "-", f"tangential induction, blade {j + 1} node {i + 1}")
    eb = energy_balance(system, sim)
    checks = validity(system, sim)
    add("EnergyMech", eb["mechanical"], "J", "kinetic + strain + gravitational energy")
    add("WorkExt", eb["work"], "J", "work of aerodynamic and generator loads since start")
    add("EnergyDiss", eb["dissipated"], "J", "energy dissipated by structural damping since start")
    add("EnergyResid", eb["residual"], "J", "energy balance residual")
    brk = system.blade_break
    if brk is not None:  # the sections beyond the broken tip do not exist after the break
        mask = np.asarray(prepare(after_break(system)).section_mask)
        after = t > brk.fault.time
        for j, i in zip(*np.nonzero(mask == 0)):
            for kind in ("Alpha", "AxInd", "TnInd"):
                data[f"AB{j + 1}N{i + 1:03d}{kind}"][1][after] = np.nan
    ds = xr.Dataset(data, coords={"Time": ("Time", t, {"units": "s"})})
    ds.attrs.update({
        "source": "jaxrotor",
        "turbine": system.turbine.name,
        "structural_model": system.structural_model,
        "n_dof_per_blade": int(system.n_dof),
        "node_radius_m": np.asarray(system.radius).tolist(),
        "num_steps": int(sim.stats["num_steps"]),
        "run_status": sim.messages()[0],
        "validity_tip_deflection_ratio_max": checks["tip_deflection_ratio"],
        "validity_tip_mach_max": checks["tip_mach"],
        "validity_rotor_speed_ratio_max": checks["rotor_speed_ratio"],
        "validity_warnings": " | ".join(checks["warnings"]),
    })
    for note in checks["warnings"]:
        warnings.warn(f"{system.turbine.name}: {note}", ValidityWarning, stacklevel=2)
    if brk is not None:
        ds.attrs.update({"break_blade": brk.fault.blade + 1, "break_node": brk.fault.node,
                         "break_time_s": brk.fault.time, "break_tip_radius_m": float(brk.tip_radius),
                         "energy_lost_at_break_J": float(eb["lost"][-1])})
    if attrs:
        ds.attrs.update({k: (v if isinstance(v, (int, float, str)) else str(v)) for k, v in attrs.items()})
    return ds


def write_netcdf(ds, path: str | os.PathLike) -> Path:
    """Write a dataset as netCDF3 (through scipy: no HDF5 library needed).

    Args:
        ds: the dataset (:func:`to_dataset`); list attributes are stored as text.
        path: the file; missing folders are created.

    Returns:
        The path.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    attrs = dict(ds.attrs)
    ds = ds.copy()
    ds.attrs = {k: (str(v) if isinstance(v, list) else v) for k, v in attrs.items()}
    ds.to_netcdf(path, engine="scipy")
    return path


def read_netcdf(path: str | os.PathLike):
    """Read a dataset written by :func:`write_netcdf` (loaded into memory).

    Args:
        path: the file.

    Returns:
        The ``xarray.Dataset``.
    """
    import xarray as xr

    with xr.open_dataset(path, engine="scipy") as ds:
        return ds.load()


def validity(system: RotorSystem, sim: Simulation) -> dict:
    r"""Cheap validity monitors of a run, over the whole run (max over time and blades).

    Times after a failed run's end are ignored.

    Args:
        system: the system that was integrated.
        sim: its :class:`Simulation`.

    Returns:
        A dict: ``tip_deflection_ratio`` = $|(\text{OoP}, \text{IP})|$ tip deflection /
        blade length, ``tip_mach`` = $|(\Omega R, U_{hub})|$ / speed of sound,
        ``rotor_speed_ratio`` = $|\Omega|$ / rated rotor speed (rated generator speed /
        gearbox ratio; NaN without a controller), and ``warnings``: one sentence per limit
        of :data:`VALIDITY_LIMITS` exceeded, naming the value, the limit and the time it
        was first exceeded.
    """
    t = np.asarray(sim.ts)
    ok = t <= float(np.asarray(sim.t_end)) + 1e-12
    rotor = system.turbine.rotor
    length = float(rotor.tip_radius - rotor.hub_radius)
    defl = np.hypot(np.asarray(sim.loads.tip_oop), np.asarray(sim.loads.tip_ip)).max(axis=-1)[ok] / length
    omega = np.abs(np.asarray(sim.states.rotor_speed))[ok]
    hub = np.asarray(jax.vmap(lambda tt: system.wind.velocity(tt, 0.0, rotor.hub_height))(sim.ts))[ok]
    mach = np.hypot(omega * float(rotor.tip_radius), hub) / float(system.turbine.environment.speed_of_sound)
    ctrl, dt = system.turbine.controller, system.turbine.drivetrain
    rated = float(ctrl.rated_generator_speed / dt.gearbox_ratio) if ctrl is not None and dt is not None else np.nan
    ratio = omega / rated
    out = {"tip_deflection_ratio": float(np.max(defl, initial=0.0)), "tip_mach": float(np.max(mach, initial=0.0)),
           "rotor_speed_ratio": float(np.max(ratio, initial=0.0)) if np.isfinite(rated) else float("nan")}
    what = {"tip_deflection_ratio": ("tip deflection / blade length", defl, "beyond the small-deflection beam model"),
            "tip_mach": ("tip Mach number", mach, "beyond the incompressible polars"),
            "rotor_speed_ratio": ("rotor speed / rated", ratio, "an overspeed")}
    notes = []
    for key, limit in VALIDITY_LIMITS.items():
        name, series, meaning = what[key]
        over = np.flatnonzero(series > limit) if np.isfinite(out[key]) else np.array([], int)
        if over.size:
            notes.append(f"{name} reached {out[key]:.3g} (limit {limit:g}, first exceeded at t = {t[ok][over[0]]:g} s): "
                         f"{meaning}")
    out["warnings"] = notes
    return out


def summary(ds, window_s: float = 30.0) -> dict[str, float]:
    """Statistics over the end of a run (blade 1 deflections).

    Args:
        ds: the run's dataset (:func:`to_dataset`).
        window_s: the length of the window at the end, s.

    Returns:
        A dict in the units of the key names (means and peak-to-peak values);
        ``window_s`` is the window actually used, ``[t_start, t_end]`` (s), and
        ``validity_warnings`` the dataset's validity notes; with a DC generator also
        ``gen_voltage_V_mean`` and ``gen_current_A_mean``; ``pitch_deg_mean`` is blade 1's.
    """
    t = ds["Time"].values
    sel = ds.sel(Time=slice(t[-1] - window_s, None))
    p2p = lambda v: float(np.ptp(sel[v].values))  # noqa: E731
    tw = sel["Time"].values
    notes = ds.attrs.get("validity_warnings", "")
    dc = {"gen_voltage_V_mean": float(sel["GenVolt"].mean()), "gen_current_A_mean": float(sel["GenCurr"].mean())} \
        if "GenVolt" in ds else {}
    return {
        "window_s": [float(tw[0]), float(tw[-1])],
        "rotor_speed_rpm_mean": float(sel["RotSpeed"].mean()),
        "oop_tip_defl_m_mean": float(sel["OoPDefl1"].mean()),
        "oop_tip_defl_m_p2p": p2p("OoPDefl1"),
        "ip_tip_defl_m_mean": float(sel["IPDefl1"].mean()),
        "ip_tip_defl_m_p2p": p2p("IPDefl1"),
        "rot_torque_Nm_mean": float(sel["RotTorq"].mean()) * 1e3,
        "rot_thrust_N_mean": float(sel["RotThrust"].mean()) * 1e3,
        "gen_power_W_mean": float(sel["GenPwr"].mean()) * 1e3,
        "pitch_deg_mean": float(sel["BldPitch1"].mean()),
        **dc,
        "validity_warnings": [w for w in notes.split(" | ") if w] if isinstance(notes, str) else list(notes),
    }


#: Typical measurement noise (one standard deviation) of the channels a turbine's sensors
#: give, in the channels' units: what ``add_sensor_noise(ds, "default")`` adds and what
#: :func:`jaxrotor.analysis.identify` assumes by default. Orders of magnitude, not one
#: datasheet: rotor speed from the generator's incremental encoder through the gearbox
#: (0.01 rpm, 0.05 % of the rated 20.5 rpm); blade tip deflections from a blade-mounted
#: laser or camera tip tracker (5 mm; strain-derived estimates are several times worse);
#: electrical power from a class-0.5 power transducer (IEC 60688: 0.5 % of the rated
#: 1.5 MW); aerodynamic torque and thrust estimated from shaft and tower strain (about 2 %
#: of rated); the DC generator's voltage and current from class-0.5 transducers (0.5 % of
#: its rated 1000 V and 1500 A). ``default`` adds those of the channels a run writes.
SENSOR_NOISE = {
    "GenVolt": 5.0, "GenCurr": 7.5,
    "RotSpeed": 0.01, "GenSpeed": 0.01 * 87.965, "GenPwr": 7.5, "GenTq": 0.005 * 8.38,
    "OoPDefl1": 0.005, "OoPDefl2": 0.005, "OoPDefl3": 0.005, "IPDefl1": 0.005, "IPDefl2": 0.005, "IPDefl3": 0.005,
    "RotTorq": 15.0, "RotThrust": 5.0,
}


def channel_names(system: RotorSystem) -> list[str]:
    """The channels :func:`to_dataset` writes for a system, without running it.

    Args:
        system: the system.

    Returns:
        The channel names, in the dataset's order.
    """
    nb, p = system.n_blades, system.radius.shape[0]
    per = lambda fmt: [fmt.format(j + 1) for j in range(nb)]  # noqa: E731
    names = ["Azimuth", "RotSpeed", *per("BldPitch{}")]
    names += [n for j in range(nb) for n in (f"OoPDefl{j + 1}", f"IPDefl{j + 1}")]
    names += [n for j in range(nb) for n in (f"RootMxb{j + 1}", f"RootMyb{j + 1}")]
    names += ["RotTorq", "RotThrust"] + [n for j in range(nb) for n in (f"B{j + 1}AeroTorq", f"B{j + 1}AeroThrust")]
    names += ["GenSpeed", "GenTq", "GenPwr"] + (["GenVolt", "GenCurr"] if system.dc_generator is not None else [])
    names += ["Wind1VelX", "Wind1VelY", "Wind1VelZ"]
    names += [f"AB{j + 1}N{i + 1:03d}{k}" for j in range(nb) for i in range(p) for k in ("Alpha", "AxInd", "TnInd")]
    return names + ["EnergyMech", "WorkExt", "EnergyDiss", "EnergyResid"]


def resolve_noise(noise: dict[str, float] | str, channels, owner: str = "noise") -> dict[str, float]:
    """The noise of each channel, checked against the channels there are.

    Args:
        noise: ``{channel: std}`` or its text form (:func:`parse_noise`); ``default``
            stands for the :data:`SENSOR_NOISE` entries of the channels there are.
        channels: the channel names there are.
        owner: the flag or key, for messages.

    Returns:
        ``{channel: std}``.

    Raises:
        InputError: a malformed entry, or a channel named explicitly that is not there
            (the message lists the channels there are).
    """
    from ..errors import InputError

    channels = list(channels)
    text = noise if isinstance(noise, str) else ",".join(f"{k}={v!r}" for k, v in noise.items())
    items = [x.strip() for x in text.split(",") if x.strip()]
    out = {k: v for k, v in SENSOR_NOISE.items() if k in channels} if "default" in items else {}
    explicit = parse_noise(",".join(x for x in items if x != "default"), owner)
    missing = [k for k in explicit if k not in channels]
    if missing:
        raise InputError(f"{owner}: no channel {missing[0]!r} in the output (channels: "
                         f"{', '.join(k for k in channels if not k.startswith('AB'))}, AB<blade>N<node>...)")
    return {**out, **explicit}


def parse_noise(text: str, owner: str = "noise") -> dict[str, float]:
    """A noise specification ``CHANNEL=STD,...`` (or ``default``: :data:`SENSOR_NOISE`).

    Args:
        text: e.g. ``"RotSpeed=0.02,OoPDefl1=0.01"``; ``"default"`` may be combined with
            overrides (``"default,RotSpeed=0.05"``).
        owner: the flag or key, for messages.

    Returns:
        ``{channel: std}`` in the channels' units.

    Raises:
        InputError: a malformed entry, a non-finite or negative standard deviation.
    """
    from ..errors import InputError

    out: dict[str, float] = {}
    for item in (x.strip() for x in str(text).split(",")):
        if not item:
            continue
        if item == "default":
            out.update(SENSOR_NOISE)
            continue
        name, sep, std = item.partition("=")
        try:
            value = float(std) if sep else None
        except ValueError:
            value = None
        if not name.strip() or value is None:
            raise InputError(f"{owner}: each entry must be CHANNEL=STD or 'default', got {item!r}")
        if not np.isfinite(value) or value < 0:
            raise InputError(f"{owner}: {name.strip()}: the standard deviation must be finite and >= 0, got {std}")
        out[name.strip()] = value
    return out


def add_sensor_noise(ds, noise: dict[str, float] | str, seed: int = 0, owner: str = "noise"):
    """The dataset with seeded Gaussian measurement noise on some channels.

    Args:
        ds: a dataset of :func:`to_dataset` (or a measurement with its channel names).
        noise: ``{channel: std}`` in the channels' units, or its text form
            (:func:`parse_noise`; ``default``: :data:`SENSOR_NOISE` where the channel is
            written).
        seed: the seed of the noise (``numpy.random.default_rng``).
        owner: the flag or key, for messages.

    Returns:
        A new dataset; each noisy channel's attributes record ``noise_std``, the dataset's
        ``noise_seed`` and ``noise``.

    Raises:
        InputError: an unknown channel (the message lists the channels there are).
    """
    noise = resolve_noise(noise, ds.data_vars, owner)
    rng = np.random.default_rng(int(seed))
    out = ds.copy()
    for name, std in noise.items():
        values = np.asarray(out[name].values, float)
        out[name] = (out[name].dims, values + std * rng.standard_normal(values.shape),
                     {**out[name].attrs, "noise_std": std})
    out.attrs.update({"noise_seed": int(seed), "noise": ",".join(f"{k}={v:g}" for k, v in noise.items())})
    return out

