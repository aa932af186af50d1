"""The measured record of an identification: the channels the model computes (OpenFAST
names and units), the signals to fit from a record (its time base and samples checked) and
the case the record was made in (its attributes, as ``jaxrotor simulate`` writes them)."""

from __future__ import annotations

import dataclasses

import jax.numpy as jnp
import numpy as np

from .. import _validate as check
from ..system import GDW_SETTINGS, SENSOR_NOISE, Case, case_settings

#: rpm per rad/s
RPM_PER_RAD_S = 30.0 / np.pi

# --- channels ----------------------------------------------------------------------------------
#: channel -> (unit, meaning); the model computes these (as :func:`jaxrotor.system.to_dataset`)
CHANNELS = {"RotSpeed": ("rpm", "rotor speed"), "GenSpeed": ("rpm", "generator speed"),
            "GenTq": ("kN m", "generator torque"), "GenPwr": ("kW", "electrical generator power"),
            "RotTorq": ("kN m", "rotor aerodynamic torque"), "RotThrust": ("kN", "rotor aerodynamic thrust")}
for _j in (1, 2, 3):
    CHANNELS.update({f"OoPDefl{_j}": ("m", f"blade {_j} out-of-plane tip deflection"),
                     f"IPDefl{_j}": ("m", f"blade {_j} in-plane tip deflection"),
                     f"B{_j}AeroTorq": ("kN m", f"blade {_j} aerodynamic torque"),
                     f"B{_j}AeroThrust": ("kN", f"blade {_j} aerodynamic thrust")})

#: the signals used by default: rotor speed and the three blades' tip deflections out of and in
#: plane (a tip tracker gives both; the in-plane ones tell an inner mass from a heavier one
#: nearby: element within 1 in 95 % of 20 random ice faults, against 65 % without them,
#: ``benchmarks/bench_identify.py``)
DEFAULT_SIGNALS = ("RotSpeed", "OoPDefl1", "OoPDefl2", "OoPDefl3", "IPDefl1", "IPDefl2", "IPDefl3")

#: default sensor noise standard deviation per channel (in the channel's unit): a good
#: encoder (0.01 rpm), tip deflection from blade-root strain or optical sensing (2 mm),
#: power and torque transducers (~0.1 % of rated)
#: the noise each fitted signal is assumed to have (channel units): the documented sensors
#: (:data:`jaxrotor.system.SENSOR_NOISE`, what ``simulate --noise default`` adds) and, for the
#: model-only channels, about 0.2 % of their rated values
DEFAULT_NOISE_STD = {**{f"B{_j}AeroTorq": 0.5 for _j in (1, 2, 3)}, **{f"B{_j}AeroThrust": 0.2 for _j in (1, 2, 3)},
                     **SENSOR_NOISE}


def channel_values(name: str, states, loads, efficiency):
    """One channel at every saved time, in the units of :data:`CHANNELS`."""
    if name == "RotSpeed":
        return states.rotor_speed * RPM_PER_RAD_S
    if name == "GenSpeed":
        return loads.generator_speed * RPM_PER_RAD_S
    if name == "GenTq":
        return loads.generator_torque / 1e3
    if name == "GenPwr":
        return loads.generator_torque * loads.generator_speed * efficiency / 1e3
    if name == "RotTorq":
        return jnp.sum(loads.blade_torque, -1) / 1e3
    if name == "RotThrust":
        return jnp.sum(loads.blade_thrust, -1) / 1e3
    j = int(name[-1]) - 1 if name[-1].isdigit() else int(name[1]) - 1
    if name.startswith("OoPDefl"):
        return loads.tip_oop[:, j]
    if name.startswith("IPDefl"):
        return -loads.tip_ip[:, j]
    if name.endswith("AeroTorq"):
        return loads.blade_torque[:, j] / 1e3
    return loads.blade_thrust[:, j] / 1e3


# --- the measured record ------------------------------------------------------------------------
def signal_names(text, source: str) -> tuple[str, ...]:
    """The channels of ``--signals`` (a comma-separated text or a sequence), each known
    (:data:`CHANNELS`) and given once; ``source`` (the flag or argument) names them in an
    :class:`InputError`."""
    names = tuple(text.split(",")) if isinstance(text, str) else tuple(text)
    names = tuple(n.strip() for n in names)
    if not names or any(not n for n in names):
        raise check.InputError(f"{source}: give comma-separated channel names, got {text!r}")
    for n in names:
        if n not in CHANNELS:
            raise check.InputError(f"{source}: unknown channel {n!r} (known: {', '.join(CHANNELS)})")
    if len(set(names)) != len(names):
        raise check.InputError(f"{source}: a channel is given twice, got {text!r}")
    return names


def noise_std_of(text, names, source: str, recorded=None) -> np.ndarray:
    """Each signal's noise standard deviation (channel units), shape (k,): from ``text``
    (one number for all or one per signal), else the record's ``recorded`` values, else
    :data:`DEFAULT_NOISE_STD`; finite and > 0, else an :class:`InputError` naming
    ``source``."""
    if text is None:  # the noise the record states (simulate --noise), else the typical sensors'
        recorded = recorded or {}
        return np.array([float(recorded.get(n, DEFAULT_NOISE_STD[n])) for n in names])
    if isinstance(text, str):
        try:
            values = [float(v) for v in text.split(",")]
        except ValueError:
            raise check.InputError(f"{source}: must be numbers separated by ',', got {text!r}") from None
    else:
        values = list(np.atleast_1d(np.asarray(text, float)))
    if len(values) == 1:
        values = values * len(names)
    if len(values) != len(names):
        raise check.InputError(f"{source}: one value, or one per signal ({len(names)}: {', '.join(names)}), got "
                               f"{len(values)} values")
    out = np.asarray(values, float)
    if not np.all(np.isfinite(out)) or np.any(out <= 0):
        raise check.InputError(f"{source}: every value must be finite and > 0, got {text!r}")
    return out


def time_base(ds, where: str) -> np.ndarray:
    """The record's ``Time``, checked: finite, increasing, uniform."""
    if "Time" not in ds.variables:
        raise check.InputError(f"{where}: no 'Time' coordinate (a record written by jaxrotor simulate has one)")
    t = np.asarray(ds["Time"].values, float)
    if t.ndim != 1 or t.size < 2 or not np.all(np.isfinite(t)):
        raise check.InputError(f"{where}: Time must be a finite 1-D time base of >= 2 samples, got {t[:5]!r}")
    dt = np.diff(t)
    if np.any(dt <= 0):
        i = int(np.argmax(dt <= 0))
        raise check.InputError(f"{where}: Time must increase, got Time[{i + 1}] = {t[i + 1]:g} s after "
                               f"Time[{i}] = {t[i]:g} s")
    if np.max(dt) - np.min(dt) > 1e-6 * max(np.max(dt), 1e-12) + 1e-9:
        raise check.InputError(f"{where}: Time must be uniformly sampled, got intervals from {np.min(dt):g} to "
                               f"{np.max(dt):g} s")
    return t


def measured_signals(ds, names, t_start: float, t_end: float, sample_rate: float, where: str = "measured"):
    """The measured samples to fit: the file's samples in ``[t_start, t_end]``, decimated.

    Args:
        ds: the measured ``xarray.Dataset`` (a ``Time`` coordinate in s).
        names: the channels.
        t_start: first time, s.
        t_end: last time, s.
        sample_rate: Hz; the file's interval is kept if it is coarser.
        where: the file name, for messages.

    Returns:
        ``(times, values)``: shape (n,), (n, k).

    Raises:
        InputError: no ``Time``, a time base that is not finite, increasing and uniform,
            a window outside the record, a missing channel, or a NaN in a used sample
            (naming the field and the value).
    """
    t = time_base(ds, where)
    dt = np.diff(t)
    if t_start < t[0] - 1e-9 or t_end > t[-1] + 1e-9:
        raise check.InputError(f"{where}: the fitted window {t_start:g}-{t_end:g} s is outside the record's Time "
                               f"{t[0]:g}-{t[-1]:g} s")
    for n in names:
        if n not in ds.variables:
            have = [c for c in CHANNELS if c in ds.variables]
            raise check.InputError(f"{where}: channel {n!r} is not in the record (it has: {', '.join(have) or 'none'})")
    stride = max(1, int(round(1.0 / (sample_rate * float(np.mean(dt))))))
    idx = np.nonzero((t >= t_start - 1e-9) & (t <= t_end + 1e-9))[0]
    idx = idx[(idx - idx[0]) % stride == 0]
    if idx.size < 2:
        raise check.InputError(f"{where}: fewer than 2 samples in the window {t_start:g}-{t_end:g} s")
    values = np.stack([np.asarray(ds[n].values, float)[idx] for n in names], axis=1)
    bad = ~np.isfinite(values)
    if bad.any():
        i, k = np.argwhere(bad)[0]
        raise check.InputError(f"{where}: {names[k]} at Time = {t[idx[i]]:g} s must be finite, got "
                               f"{float(values[i, k])!r}")
    return t[idx], values


def case_from_attrs(attrs: dict, where: str, case: Case | None) -> Case:
    """The :class:`jaxrotor.system.Case` a record was made in: ``case`` (its faults dropped)
    if given, else the record's attributes (every scalar setting, as ``simulate`` writes
    them; those the case does not use are not taken as the user's choice), each named
    ``"{where}: attribute NAME"`` in a message."""
    if case is not None:
        return dataclasses.replace(case, faults=()).validate()
    values, sources = {}, {}
    for s in case_settings():
        # the output stem and the sensor noise describe the record, not the turbine's case
        if s.name in attrs and s.name not in ("output", "noise", "noise_seed"):
            v = attrs[s.name]
            if s.type is bool:
                v = bool(v)
            elif s.type is int:
                v = int(v)
            elif s.type is float:
                v = float(v)
            elif s.type is str:
                v = str(v)
            else:
                continue
            values[s.name] = v
            sources[s.name] = f"{where}: attribute {s.name}"
    # simulate writes every scalar setting, used or not: those the case does not use are
    # not the user's choice here
    if values.get("structural_model", "reduced") != "reduced":
        for name in ("n_flap", "n_edge"):
            sources.pop(name, None)
    if values.get("turbulence_seed") is None:
        sources.pop("turbulence_intensity", None)
    if values.get("inflow_model", "bemt") != "gdw":
        for name in GDW_SETTINGS:
            sources.pop(name, None)
    return Case(**values, sources=sources).validate()
