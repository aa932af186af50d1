"""Simulation outputs: channels with OpenFAST names and units, as an ``xarray.Dataset``;
netCDF files; the energy balance (thesis ch. 4.2.1); summary statistics.

Channels (OpenFAST names where OpenFAST has the channel, ``../shared/design/MODEL_NOTES.md``):
``Time`` [s], ``Azimuth`` [deg], ``RotSpeed`` [rpm], ``BldPitch1..3`` [deg],
``OoPDefl1..3`` / ``IPDefl1..3`` [m] (blade tip deflection out of plane, downwind, and in
plane; ``IPDefl`` is positive *against* the rotation, as ElastoDyn's ``yc`` axis),
``RotTorq`` [kN m] and ``RotThrust`` [kN] (aerodynamic), ``GenSpeed`` [rpm],
``GenTq`` [kN m], ``GenPwr`` [kW] (electrical), ``Wind1VelX`` [m/s] (hub-height wind);
per blade ``B1AeroTorq`` [kN m], ``B1AeroThrust`` [kN] (no OpenFAST equivalent); per
element ``AB1N001Alpha`` [deg], ``AB1N001AxInd`` [-], ``AB1N001TnInd`` [-]; energy balance
``EnergyMech``, ``WorkExt``, ``EnergyDiss``, ``EnergyResid`` [J].
"""

from __future__ import annotations

import os
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

from ..structure.assembly import energies
from .integrate import Simulation
from .rotor_system import RotorSystem

_RPM = 30.0 / np.pi


def energy_balance(system: RotorSystem, sim: Simulation) -> dict[str, np.ndarray]:
    """Energy bookkeeping along the run (J), each (n,):

    ``mechanical`` = kinetic + strain + gravitational energy of rotor, drivetrain and blades
    (:func:`jaxrotor.structure.energies`), ``work`` = work of the aerodynamic and generator
    loads since t0, ``dissipated`` = energy dissipated by structural damping since t0, and
    ``residual = mechanical - mechanical(t0) - work + dissipated``, which is zero for an exact
    solution (the conservation check of thesis Fig. 4.3). With the rotor-elastic coupling off
    (the thesis' comparisons with FAST) the equations are not derived from one Lagrangian
    and the residual measures that modelling inconsistency as well as integration error.
    """
    st = sim.states
    e = jax.vmap(lambda q, qd, az, w, th: energies(system.structure, q, qd, az, w, th)["total"])(
        st.q, st.qdot, st.azimuth, st.rotor_speed, sim.loads.pitch
    )
    e = np.asarray(e)
    work = np.asarray(st.work)
    diss = np.asarray(st.dissipation)
    return dict(mechanical=e, work=work, dissipated=diss, residual=e - e[0] - work + diss)


def to_dataset(system: RotorSystem, sim: Simulation, attrs: dict | None = None):
    """The run as an ``xarray.Dataset`` on dimension ``Time`` (module docstring)."""
    import xarray as xr

    ld, st = sim.loads, sim.states
    nb = system.n_blades
    t = np.asarray(sim.ts)
    data: dict[str, tuple] = {}

    def add(name, values, units, long_name):
        data[name] = ("Time", np.asarray(values, float), {"units": units, "long_name": long_name})

    add("Azimuth", np.mod(np.degrees(np.asarray(st.azimuth)), 360.0), "deg", "rotor azimuth (blade 1 up at 0)")
    add("RotSpeed", np.asarray(st.rotor_speed) * _RPM, "rpm", "rotor speed")
    for j in range(nb):
        add(f"BldPitch{j + 1}", np.degrees(np.asarray(ld.pitch)), "deg", f"blade {j + 1} pitch")
    for j in range(nb):
        add(f"OoPDefl{j + 1}", np.asarray(ld.tip_oop)[:, j], "m", f"blade {j + 1} out-of-plane tip deflection")
        add(f"IPDefl{j + 1}", -np.asarray(ld.tip_ip)[:, j], "m",
            f"blade {j + 1} in-plane tip deflection (positive against the rotation)")
    add("RotTorq", np.asarray(ld.blade_torque).sum(-1) / 1e3, "kN m", "rotor aerodynamic torque")
    add("RotThrust", np.asarray(ld.blade_thrust).sum(-1) / 1e3, "kN", "rotor aerodynamic thrust")
    for j in range(nb):
        add(f"B{j + 1}AeroTorq", np.asarray(ld.blade_torque)[:, j] / 1e3, "kN m", f"blade {j + 1} aerodynamic torque")
        add(f"B{j + 1}AeroThrust", np.asarray(ld.blade_thrust)[:, j] / 1e3, "kN", f"blade {j + 1} aerodynamic thrust")
    eff = system.turbine.controller.generator_efficiency if system.turbine.controller is not None else 1.0
    add("GenSpeed", np.asarray(ld.generator_speed) * _RPM, "rpm", "generator speed")
    add("GenTq", np.asarray(ld.generator_torque) / 1e3, "kN m", "generator torque (high-speed shaft)")
    add("GenPwr", np.asarray(ld.generator_torque * ld.generator_speed) * float(eff) / 1e3, "kW",
        "electrical generator power")
    hub = jax.vmap(lambda tt: system.wind.velocity(tt, 0.0, system.turbine.rotor.hub_height))(sim.ts)
    add("Wind1VelX", hub, "m/s", "hub-height longitudinal wind")
    alpha, ax, tn = (np.asarray(v) for v in (ld.angle_of_attack, ld.axial_induction, ld.tangential_induction))
    for j in range(nb):
        for i in range(alpha.shape[-1]):
            tag = f"AB{j + 1}N{i + 1:03d}"
            add(f"{tag}Alpha", np.degrees(alpha[:, j, i]), "deg", f"angle of attack, blade {j + 1} node {i + 1}")
            add(f"{tag}AxInd", ax[:, j, i], "-", f"axial induction, blade {j + 1} node {i + 1}")
            add(f"{tag}TnInd", tn[:, j, i], "-", f"tangential induction, blade {j + 1} node {i + 1}")
    eb = energy_balance(system, sim)
    add("EnergyMech", eb["mechanical"], "J", "kinetic + strain + gravitational energy")
    add("WorkExt", eb["work"], "J", "work of aerodynamic and generator loads since start")
    add("EnergyDiss", eb["dissipated"], "J", "energy dissipated by structural damping since start")
    add("EnergyResid", eb["residual"], "J", "energy balance residual")
    ds = xr.Dataset(data, coords={"Time": ("Time", t, {"units": "s"})})
    ds.attrs.update({
        "source": "jaxrotor",
        "turbine": system.turbine.name,
        "structural_model": system.structural_model,
        "n_dof_per_blade": int(system.n_dof),
        "node_radius_m": np.asarray(system.radius).tolist(),
        "num_steps": int(sim.stats["num_steps"]),
    })
    if attrs:
        ds.attrs.update({k: (v if isinstance(v, (int, float, str)) else str(v)) for k, v in attrs.items()})
    return ds


def write_netcdf(ds, path: str | os.PathLike) -> Path:
    """Write the dataset (netCDF3 through scipy: no HDF5 library needed)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    attrs = dict(ds.attrs)
    ds = ds.copy()
    ds.attrs = {k: (str(v) if isinstance(v, list) else v) for k, v in attrs.items()}
    ds.to_netcdf(path, engine="scipy")
    return path


def read_netcdf(path: str | os.PathLike):
    """Read a dataset written by :func:`write_netcdf` (loaded into memory)."""
    import xarray as xr

    with xr.open_dataset(path, engine="scipy") as ds:
        return ds.load()


def summary(ds, window_s: float = 30.0) -> dict[str, float]:
    """Statistics over the last ``window_s`` seconds (blade 1 deflections)."""
    t = ds["Time"].values
    sel = ds.sel(Time=slice(t[-1] - window_s, None))
    p2p = lambda v: float(np.ptp(sel[v].values))  # noqa: E731
    return {
        "rotor_speed_rpm_mean": float(sel["RotSpeed"].mean()),
        "oop_tip_defl_m_mean": float(sel["OoPDefl1"].mean()),
        "oop_tip_defl_m_p2p": p2p("OoPDefl1"),
        "ip_tip_defl_m_mean": float(sel["IPDefl1"].mean()),
        "ip_tip_defl_m_p2p": p2p("IPDefl1"),
        "rot_torque_Nm_mean": float(sel["RotTorq"].mean()) * 1e3,
        "rot_thrust_N_mean": float(sel["RotThrust"].mean()) * 1e3,
        "gen_power_W_mean": float(sel["GenPwr"].mean()) * 1e3,
    }
