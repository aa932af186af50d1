"""Modal analysis of a rotating blade and Campbell diagrams.

At fixed rotor speed ``Omega`` (rad/s), pitch ``theta`` and (optionally) azimuth ``phi``, the
clamped blade's linearised free vibration (Coriolis coupling with the axial motion neglected,
as in BModes) is the symmetric generalized eigenproblem

    K(Omega, theta, phi) v = omega^2 M v,
    K = K_el + Omega^2 (Kc - M_yy(theta)) - g cos(phi) Km     (assembly.py, thesis Eq. 3.30)

solved differentiably as ``eigh(L^-1 K L^-T)`` with ``M = L L^T`` (Cholesky). Mode shapes are
mass-normalised (``v^T M v = 1``). A mode is *flap* when more than half of its kinetic energy
(``v^T M_ff v``) lies in the flapwise DOFs of the pitched blade frame, else *edge*.

A negative eigenvalue (buckling, e.g. in-plane softening beyond the first edge frequency) is
reported as a negative frequency ``-sqrt(-lambda) / 2 pi``.
"""

from __future__ import annotations

import dataclasses

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Bool, Float

from ._operators import BladeOperators, RotorModel, StructureOptions, effective_stiffness


class ModalResult(eqx.Module):
    """Natural frequencies and mode shapes of one blade, ascending.

    Attributes:
        frequencies_hz: (k,). shapes: mass-normalised mode vectors as columns, (k, k).
        flap_fraction: kinetic-energy fraction of each mode in the flap DOFs, (k,).
        is_flap: ``flap_fraction > 0.5``, (k,).
    """

    frequencies_hz: Float[Array, " k"]
    shapes: Float[Array, "k k"]
    flap_fraction: Float[Array, " k"]
    is_flap: Bool[Array, " k"]

    def first_flap_edge(self, n: int = 3):
        """The first ``n`` flap and first ``n`` edge frequencies, Hz: ``(flap (n,), edge (n,))``.

        Works under jit (a stable sort on the class). If a class has fewer than ``n`` modes the
        remaining entries come from the other class; check ``is_flap`` for such small models.
        """
        k = self.frequencies_hz.shape[-1]
        idx = jnp.arange(k)
        order_f = jnp.argsort(jnp.where(self.is_flap, idx, idx + k))
        order_e = jnp.argsort(jnp.where(self.is_flap, idx + k, idx))
        return self.frequencies_hz[order_f[:n]], self.frequencies_hz[order_e[:n]]

    def mode_indices(self, n_flap: int, n_edge: int):
        """Indices of the first ``n_flap`` flap and ``n_edge`` edge modes (ascending frequency)."""
        k = self.frequencies_hz.shape[-1]
        idx = jnp.arange(k)
        order_f = jnp.argsort(jnp.where(self.is_flap, idx, idx + k))[:n_flap]
        order_e = jnp.argsort(jnp.where(self.is_flap, idx + k, idx))[:n_edge]
        return jnp.sort(jnp.concatenate([order_f, order_e]))


def generalized_eigh(k, m):
    """``K v = lambda M v`` for symmetric K and SPD M via Cholesky; ``(lambda (k,), V (k, k))``,
    ``V^T M V = I``: ``eigh(L^-1 K L^-T)`` after a Jacobi scaling, eigenvalues refined by the
    Rayleigh quotient. Differentiable (``jnp.linalg.eigh``; distinct eigenvalues)."""
    # Jacobi scaling first (displacement and slope DOFs differ by the element length)
    d = 1.0 / jnp.sqrt(jnp.diag(m))
    m = d[:, None] * m * d[None, :]
    k = d[:, None] * k * d[None, :]
    chol = jnp.linalg.cholesky(m)
    linv_k = jax.scipy.linalg.solve_triangular(chol, k, lower=True)
    a = jax.scipy.linalg.solve_triangular(chol, linv_k.T, lower=True)
    a = 0.5 * (a + a.T)
    lam, y = jnp.linalg.eigh(a)
    v = jax.scipy.linalg.solve_triangular(chol.T, y, lower=False)
    # Rayleigh-quotient refinement: eigh's absolute error ~ eps * lambda_max (kHz element
    # modes) would cost the low modes ~1e-9 relative accuracy; the quotient's error is
    # quadratic in the eigenvector error.
    lam = jnp.einsum("ij,ik,kj->j", v, k, v) / jnp.einsum("ij,ik,kj->j", v, m, v)
    return lam, d[:, None] * v


def blade_modes(ops: BladeOperators, options: StructureOptions = StructureOptions(), rotor_speed=0.0,
                pitch=0.0, azimuth=0.0, gravity=False, g=9.80665, crack_open=None) -> ModalResult:
    """Natural frequencies and mode shapes of one blade (module docstring).

    Args:
        ops: operators of one blade (``model.blade(j)``, FEM or reduced).
        options: switches (centrifugal stiffening, in-plane softening, gravity stiffness).
        rotor_speed: rad/s. pitch: rad. azimuth: rad (gravity stiffness only).
        gravity: include the gravity geometric stiffness at ``azimuth`` (static flag).
        g: m/s^2. crack_open: ``True`` to use the open-crack stiffness (bilinear fault).
    """
    kk = effective_stiffness(ops, with_gravity(options, gravity), rotor_speed, pitch, azimuth, g,
                             crack_open=crack_open)
    lam, v = generalized_eigh(kk, ops.mass)
    freq = jnp.sign(lam) * jnp.sqrt(jnp.abs(lam)) / (2 * jnp.pi)
    ef = jnp.einsum("ij,ik,kj->j", v, ops.mass_ff, v)
    et = jnp.einsum("ij,ik,kj->j", v, ops.mass, v)
    frac = ef / et
    return ModalResult(frequencies_hz=freq, shapes=v, flap_fraction=frac, is_flap=frac > 0.5)


def with_gravity(options: StructureOptions, gravity: bool) -> StructureOptions:
    """``options`` with the gravity load and the gravity stiffness kept only when ``gravity``
    is true (and they are on in ``options``)."""
    return dataclasses.replace(options, gravity=bool(gravity) and options.gravity,
                               gravity_stiffness=bool(gravity) and options.gravity_stiffness)


def rotor_blade_modes(model: RotorModel, rotor_speed=0.0, pitch=0.0, blade: int = 0, azimuth=0.0,
                      gravity=False) -> ModalResult:
    """:func:`blade_modes` of blade ``blade`` of a :class:`RotorModel` (its own options, g)."""
    return blade_modes(model.blade(blade), model.options, rotor_speed, pitch, azimuth, gravity,
                       model.gravity)


class CampbellData(eqx.Module):
    """Blade frequencies against rotor speed.

    Attributes:
        rotor_speed: rad/s, (N,). flap_hz, edge_hz: (N, n) first n flap / edge frequencies.
        frequencies_hz: all frequencies, (N, k). is_flap: (N, k).
    """

    rotor_speed: Float[Array, " N"]
    flap_hz: Float[Array, "N n"]
    edge_hz: Float[Array, "N n"]
    frequencies_hz: Float[Array, "N k"]
    is_flap: Bool[Array, "N k"]

    @property
    def rpm(self):
        return self.rotor_speed * 30.0 / jnp.pi


def campbell(model: RotorModel, rotor_speeds, pitch=0.0, n_modes: int = 3, blade: int = 0) -> CampbellData:
    """Campbell diagram data: first ``n_modes`` flap and edge frequencies at each rotor speed
    (rad/s, (N,)), vmapped (gravity off)."""
    ops = model.blade(blade)
    speeds = jnp.asarray(rotor_speeds, float)

    def one(w):
        r = blade_modes(ops, model.options, w, pitch, gravity=False)
        f, e = r.first_flap_edge(n_modes)
        return f, e, r.frequencies_hz, r.is_flap

    f, e, fr, isf = jax.vmap(one)(speeds)
    return CampbellData(rotor_speed=speeds, flap_hz=f, edge_hz=e, frequencies_hz=fr, is_flap=isf)


def plot_campbell(data: CampbellData, path, harmonics=(1, 3, 6), title="Campbell diagram"):
    """Write a Campbell diagram PNG (matplotlib, Agg): flap and edge frequencies vs rotor speed
    (rpm) with the ``nP`` excitation lines. Returns the path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rpm = np.asarray(data.rpm)
    fig, ax = plt.subplots(figsize=(7, 5))
    for i in range(data.flap_hz.shape[1]):
        ax.plot(rpm, np.asarray(data.flap_hz[:, i]), "b-", label="flap" if i == 0 else None)
        ax.plot(rpm, np.asarray(data.edge_hz[:, i]), "r--", label="edge" if i == 0 else None)
    for h in harmonics:
        ax.plot(rpm, h * rpm / 60.0, "k:", lw=0.8)
        ax.annotate(f"{h}P", (rpm[-1], h * rpm[-1] / 60.0), fontsize=8)
    ax.set_xlabel("rotor speed (rpm)")
    ax.set_ylabel("frequency (Hz)")
    ax.set_title(title)
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def modal_damping_ratios(ops: BladeOperators, result: ModalResult):
    """Damping ratio of each mode, ``v^T C v / (2 omega)`` for mass-normalised ``v`` (the
    Rayleigh C of the operators; exact for Rayleigh damping at Omega = 0), (k,)."""
    omega = 2 * jnp.pi * result.frequencies_hz
    return jnp.einsum("ij,ik,kj->j", result.shapes, ops.damping, result.shapes) / (2 * omega)
