"""Figures (matplotlib, headless ``Agg`` backend). Each function writes one PNG and
returns its path."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_cp_surface(surface, path: str | os.PathLike, title: str = "") -> Path:
    """Filled contours of Cp over (TSR, pitch deg), with the optimum marked."""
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
