r"""Modal analysis of a rotating blade and Campbell diagrams.

At fixed rotor speed $\Omega$ (rad/s), pitch $\theta$ and (optionally) azimuth $\phi$, the
clamped blade's linearised free vibration (Coriolis coupling with the axial motion neglected,
as in BModes) is the symmetric generalized eigenproblem

$$K(\Omega, \theta, \phi)\, v = \omega^2 M v, \qquad
K = K_{el} + \Omega^2 \left(K_c - M_{yy}(\theta)\right) - g \cos\phi\, K_m$$

(:func:`jaxrotor.structure.effective_stiffness`, thesis Eq. 3.30), solved differentiably as
$\operatorname{eigh}(L^{-1} K L^{-T})$ with $M = L L^T$ (Cholesky). Mode shapes are
mass-normalised ($v^T M v = 1$). A mode is *flap* when more than half of its kinetic
energy ($v^T M_{ff} v$) lies in the flapwise DOFs of the pitched blade frame, else *edge*.

A negative eigenvalue (buckling, e.g. in-plane softening beyond the first edge frequency) is
reported as a negative frequency $-\sqrt{-\lambda} / 2\pi$.

The rotating modes are checked in ``tests/structure/test_modal.py`` against Hodges &
Rutkowski's rotating uniform cantilever and against the thesis' tables.

??? cite "References"

    - D. Ju, "Modeling of a Wind Turbine Rotor-Blade System and its Applications", PhD
      thesis, University of Calgary, 2017, doi:10.11575/PRISM/26945.
    - D. H. Hodges, M. J. Rutkowski, "Free-vibration analysis of rotating beams by a
      variable-order finite-element method", AIAA Journal 19(11), 1459-1466, 1981.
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
        frequencies_hz: natural frequencies, Hz, shape (k,) (negative for a negative
            eigenvalue).
        shapes: mass-normalised mode vectors as columns, shape (k, k).
        flap_fraction: kinetic-energy fraction of each mode in the flap DOFs, shape (k,).
        is_flap: ``flap_fraction > 0.5``, shape (k,).
    """

    frequencies_hz: Float[Array, " k"]
    shapes: Float[Array, "k k"]
    flap_fraction: Float[Array, " k"]
    is_flap: Bool[Array, " k"]

    def first_flap_edge(self, n: int = 3):
        """The first flap and edge frequencies.

        Works under jit (a stable sort on the class). If a class has fewer than ``n`` modes the
        remaining entries come from the other class; check ``is_flap`` for such small models.

        Args:
            n: how many of each (static).

        Returns:
            ``(flap, edge)``, Hz, each shape (n,).
        """
        k = self.frequencies_hz.shape[-1]
        idx = jnp.arange(k)
        order_f = jnp.argsort(jnp.where(self.is_flap, idx, idx + k))
        order_e = jnp.argsort(jnp.where(self.is_flap, idx + k, idx))
        return self.frequencies_hz[order_f[:n]], self.frequencies_hz[order_e[:n]]

    def mode_indices(self, n_flap: int, n_edge: int):
        """Indices of the first flap and edge modes.

        Args:
            n_flap: how many flap modes (static).
            n_edge: how many edge modes (static).

        Returns:
            The indices, sorted (ascending frequency), shape (n_flap + n_edge,).
        """
        k = self.frequencies_hz.shape[-1]
        idx = jnp.arange(k)
        order_f = jnp.argsort(jnp.where(self.is_flap, idx, idx + k))[:n_flap]
        order_e = jnp.argsort(jnp.where(self.is_flap, idx + k, idx))[:n_edge]
        return jnp.sort(jnp.concatenate([order_f, order_e]))


def generalized_eigh(k, m):
    r"""The generalized symmetric eigenproblem $K v = \lambda M v$.

    $\operatorname{eigh}(L^{-1} K L^{-T})$ ($M = L L^T$, Cholesky) after a Jacobi scaling,
    eigenvalues refined by the Rayleigh quotient. Differentiable (``jnp.linalg.eigh``;
    distinct eigenvalues).

    Args:
        k: symmetric $K$, shape (k, k).
        m: symmetric positive definite $M$, shape (k, k).

    Returns:
        ``(lam, v)``: the eigenvalues, ascending, shape (k,), and the eigenvectors as
        columns with $V^T M V = I$, shape (k, k).
    """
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
    r"""Natural frequencies and mode shapes of one blade (module docstring).

    Args:
        ops: operators of one blade (``model.blade(j)``, FEM or reduced).
        options: switches (centrifugal stiffening, in-plane softening, gravity stiffness).
        rotor_speed: $\Omega$, rad/s.
        pitch: $\theta$, rad.
        azimuth: $\phi$, rad (gravity stiffness only).
        gravity: include the gravity geometric stiffness at ``azimuth`` (static flag).
        g: gravitational acceleration, m/s^2.
        crack_open: ``True`` to use the open-crack stiffness (bilinear fault).

    Returns:
        The :class:`ModalResult`.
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
    """Switches with gravity kept or dropped.

    Args:
        options: the switches.
        gravity: keep the gravity load and the gravity stiffness (where they are on in
            ``options``).

    Returns:
        The :class:`StructureOptions`.
    """
    return dataclasses.replace(options, gravity=bool(gravity) and options.gravity,
                               gravity_stiffness=bool(gravity) and options.gravity_stiffness)


def rotor_blade_modes(model: RotorModel, rotor_speed=0.0, pitch=0.0, blade: int = 0, azimuth=0.0,
                      gravity=False) -> ModalResult:
    """:func:`blade_modes` of one blade of a :class:`RotorModel` (its own options and $g$).

    Args:
        model: the :class:`RotorModel`.
        rotor_speed: rad/s.
        pitch: rad.
        blade: the blade, 0-based.
        azimuth: rad (gravity stiffness only).
        gravity: include the gravity geometric stiffness (static flag).

    Returns:
        The :class:`ModalResult`.
    """
    return blade_modes(model.blade(blade), model.options, rotor_speed, pitch, azimuth, gravity,
                       model.gravity)


class CampbellData(eqx.Module):
    """Blade frequencies against rotor speed.

    Attributes:
        rotor_speed: rotor speeds, rad/s, shape (N,).
        flap_hz: the first n flap frequencies, Hz, shape (N, n).
        edge_hz: the first n edge frequencies, Hz, shape (N, n).
        frequencies_hz: all frequencies, Hz, shape (N, k).
        is_flap: whether each mode is a flap mode, shape (N, k).
    """

    rotor_speed: Float[Array, " N"]
    flap_hz: Float[Array, "N n"]
    edge_hz: Float[Array, "N n"]
    frequencies_hz: Float[Array, "N k"]
    is_flap: Bool[Array, "N k"]

    @property
    def rpm(self):
        """The rotor speeds in rpm, shape (N,)."""
        return self.rotor_speed * 30.0 / jnp.pi


def campbell(model: RotorModel, rotor_speeds, pitch=0.0, n_modes: int = 3, blade: int = 0) -> CampbellData:
    """Campbell diagram data: the first flap and edge frequencies at each rotor speed,
    vmapped (gravity off).

    Args:
        model: the :class:`RotorModel`.
        rotor_speeds: rad/s, shape (N,).
        pitch: rad.
        n_modes: flap and edge modes each (static).
        blade: the blade, 0-based.

    Returns:
        The :class:`CampbellData`.
    """
    ops = model.blade(blade)
    speeds = jnp.asarray(rotor_speeds, float)

    def one(w):
        r = blade_modes(ops, model.options, w, pitch, gravity=False)
        f, e = r.first_flap_edge(n_modes)
        return f, e, r.frequencies_hz, r.is_flap

    f, e, fr, isf = jax.vmap(one)(speeds)
    return CampbellData(rotor_speed=speeds, flap_hz=f, edge_hz=e, frequencies_hz=fr, is_flap=isf)


def plot_campbell(data: CampbellData, path, harmonics=(1, 3, 6), title="Campbell diagram"):
    """Write a Campbell diagram PNG (matplotlib, Agg).

    Flap and edge frequencies against rotor speed (rpm) with the ``nP`` excitation lines.

    Args:
        data: the :class:`CampbellData`.
        path: the PNG file.
        harmonics: the excitation orders $n$ to draw.
        title: the plot title.

    Returns:
        ``path``.
    """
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
    r"""Damping ratio of each mode, $v^T C v / (2 \omega)$ for mass-normalised $v$.

    $C$ is the Rayleigh damping of the operators; exact for Rayleigh damping at
    $\Omega = 0$.

    Args:
        ops: the blade's operators (with damping).
        result: its modes (:func:`blade_modes`).

    Returns:
        The damping ratios, shape (k,).
    """
    omega = 2 * jnp.pi * result.frequencies_hz
    return jnp.einsum("ij,ik,kj->j", result.shapes, ops.damping, result.shapes) / (2 * omega)
