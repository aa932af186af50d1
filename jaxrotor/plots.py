"""Figures (matplotlib, headless ``Agg`` backend). Each function writes one PNG and
returns its path."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

__all__ = ["amplitude_spectrum", "plot_cp_surface", "plot_del_curve", "plot_power_curve", "plot_simulation"]


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_cp_surface(surface, path: str | os.PathLike, title: str = "") -> Path:
    """Filled contours of Cp over (TSR, pitch in deg), with the optimum marked.

    Args:
        surface: a :class:`jaxrotor.aero.CpSurface`.
        path: the PNG file.
        title: the plot title (default "Power coefficient (steady BEM)").

    Returns:
        The path.
    """
    plt = _pyplot()
    tsr = np.asarray(surface.tsr)
    pitch = np.degrees(np.asarray(surface.pitch))
    cp = np.asarray(surface.cp)
    fig, ax = plt.subplots(figsize=(7, 5), dpi=120)
    levels = np.linspace(0.0, max(float(np.nanmax(cp)), 1e-3), 25)
    cs = ax.contourf(tsr, pitch, np.clip(cp, 0.0, None).T, levels=levels, cmap="viridis")
    ax.contour(tsr, pitch, cp.T, levels=levels[::4], colors="k", linewidths=0.4)
    i, j = np.unravel_index(int(np.nanargmax(cp)), cp.shape)
    ax.plot(tsr[i], pitch[j], "r*", ms=12, label=f"Cp max {cp[i, j]:.4f} (TSR {tsr[i]:.2f}, {pitch[j]:.2f} deg)")
    fig.colorbar(cs, ax=ax, label="Cp (negative values shown as 0)")
    ax.set_xlabel("tip-speed ratio (-)")
    ax.set_ylabel("blade pitch (deg)")
    ax.set_title(title or "Power coefficient (steady BEM)")
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path)
    plt.close(fig)
    return path


def amplitude_spectrum(t, x):
    """Single-sided amplitude spectrum of a uniformly sampled signal.

    The mean is removed and a Hann window applied, with its amplitude correction.

    Args:
        t: sample times, s, shape (n,), uniform.
        x: the signal, shape (n,).

    Returns:
        ``(frequency, amplitude)``: Hz, and the amplitude in the units of ``x``, each
        shape (n // 2 + 1,).
    """
    t = np.asarray(t)
    x = np.asarray(x, float) - np.mean(x)
    n = x.size
    w = np.hanning(n)
    spec = np.fft.rfft(x * w)
    amp = 2.0 * np.abs(spec) / np.sum(w)
    return np.fft.rfftfreq(n, d=float(t[1] - t[0])), amp


def plot_simulation(ds, path: str | os.PathLike, title: str = "", spectrum_from: float | None = None) -> Path:
    """Time series and amplitude spectra of a run.

    Time series (left) and amplitude spectra (right) of rotor speed, tip deflections,
    rotor torque and thrust (and the generator voltage with a DC generator), with the 1P and
    3P lines.

    Args:
        ds: the run's dataset (:func:`jaxrotor.system.to_dataset`).
        path: the PNG file; missing folders are created.
        title: the plot title (default "jaxrotor simulation").
        spectrum_from: the spectra use the samples from this time on, s (default: the
            second half of the run).

    Returns:
        The path.
    """
    plt = _pyplot()
    rows = [("RotSpeed", ["RotSpeed"], "rpm"), ("OoPDefl", ["OoPDefl1", "OoPDefl2", "OoPDefl3"], "m"),
            ("IPDefl", ["IPDefl1", "IPDefl2", "IPDefl3"], "m"), ("RotTorq", ["RotTorq"], "kN m"),
            ("RotThrust", ["RotThrust"], "kN")]
    if "GenVolt" in ds:  # a DC generator: its voltage, as thesis Fig. 6.3e-f
        rows.append(("GenVolt", ["GenVolt"], "V"))
    t = ds["Time"].values
    t_from = t[len(t) // 2] if spectrum_from is None else spectrum_from
    sel = t >= t_from
    f1p = float(ds["RotSpeed"].values[sel].mean()) / 60.0
    fig, axes = plt.subplots(len(rows), 2, figsize=(12, 2.2 * len(rows)), dpi=100)
    for (label, names, unit), (ax_t, ax_f) in zip(rows, axes):
        for name in names:
            ax_t.plot(t, ds[name].values, lw=0.8, label=name)
            f, a = amplitude_spectrum(t[sel], ds[name].values[sel])
            ax_f.semilogy(f, np.maximum(a, 1e-12), lw=0.8, label=name)
        for k, ls in ((1, "--"), (3, ":")):
            ax_f.axvline(k * f1p, color="k", ls=ls, lw=0.6)
        ax_t.set_ylabel(f"{label} ({unit})")
        ax_f.set_xlim(0, max(4.0, 7 * f1p))
        ax_t.legend(fontsize=7, loc="best")
    axes[-1, 0].set_xlabel("time (s)")
    axes[-1, 1].set_xlabel(f"frequency (Hz); dashed 1P = {f1p:.3f} Hz, dotted 3P")
    axes[0, 0].set_title(title or "jaxrotor simulation")
    axes[0, 1].set_title(f"amplitude spectra, t >= {t_from:.0f} s")
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
    return path


def plot_power_curve(ds, path: str | os.PathLike, title: str = "") -> Path:
    """The mean electrical power of every member against its mean wind speed, and the bins'
    means with the seeds' standard deviation (a sweep of :func:`jaxrotor.sweeps.run_load_cases`).

    Args:
        ds: the sweep's dataset.
        path: the PNG file.
        title: the plot title.

    Returns:
        The path.
    """
    from .sweeps import bin_table

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=120)
    ok = ds.status.values == "ok"
    ax.plot(ds.wind_speed.values[ok], ds.power_kW_mean.values[ok], "o", ms=3, alpha=0.5, label="members")
    for a in np.unique(ds.shear_exponent.values):
        rows = [r for r in bin_table(ds) if r["shear"] == a]
        ax.errorbar([r["wind"] for r in rows], [r["power_kW_mean"] for r in rows],
                    yerr=[r["power_kW_std"] for r in rows], marker="s", capsize=3, label=f"bin mean, shear {a:g}")
    ax.set_xlabel("hub-height mean wind speed (m/s)")
    ax.set_ylabel("electrical power (kW)")
    ax.set_title(title or f"Power curve ({ds.attrs['tmax_s'] - ds.attrs['transient_s']:g} s per member after "
                          f"{ds.attrs['transient_s']:g} s)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path)
    plt.close(fig)
    return path


def plot_del_curve(ds, path: str | os.PathLike, title: str = "") -> Path:
    """The bins' 1 Hz damage-equivalent loads of the blade root moments (blade 1, flap and
    edge) and the rotor torque and thrust against the mean wind speed.

    Args:
        ds: the sweep's dataset (:func:`jaxrotor.sweeps.run_load_cases`).
        path: the PNG file.
        title: the plot title.

    Returns:
        The path.
    """
    from .sweeps import bin_table

    plt = _pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.5), dpi=120)
    a0 = float(np.unique(ds.shear_exponent.values)[0])
    rows = [r for r in bin_table(ds) if r["shear"] == a0]
    v = [r["wind"] for r in rows]
    for name in ("RootMyb1", "RootMxb1"):
        axes[0].plot(v, [r[f"{name}_DEL"] for r in rows], "o-", label=f"{name} (m = 10)")
    for name in ("RotTorq", "RotThrust"):
        axes[1].plot(v, [r[f"{name}_DEL"] for r in rows], "s-", label=f"{name} (m = 4)")
    axes[0].set_ylabel("1 Hz DEL (kN m)")
    axes[1].set_ylabel("1 Hz DEL (kN m, kN)")
    for ax in axes:
        ax.set_xlabel("hub-height mean wind speed (m/s)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title or f"Damage-equivalent loads per bin (shear {a0:g}, seeds' mean damage)")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path)
    plt.close(fig)
    return path
