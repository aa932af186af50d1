r"""Seeded turbulent wind fields: IEC 61400-1 Ed. 3 Kaimal spectra and exponential
coherence, synthesised with Veers' method.

Model (IEC 61400-1 Ed. 3, Annex B, normal turbulence model NTM):

- Longitudinal standard deviation $\sigma_1 = I_{ref} (0.75 V_{hub} + 5.6)$ with
  $I_{ref}$ = 0.18 / 0.16 / 0.14 / 0.12 for classes A+ (Ed. 4) / A / B / C, or
  $\sigma_1 = I V_{hub}$ for a given turbulence intensity $I$. $\sigma_v = 0.8 \sigma_1$,
  $\sigma_w = 0.5 \sigma_1$.
- Turbulence scale parameter $\Lambda_1 = 0.7 \min(z_{hub}, 60\ \text{m})$; Kaimal
  integral scales $L_u = 8.1 \Lambda_1$, $L_v = 2.7 \Lambda_1$, $L_w = 0.66 \Lambda_1$.
- Kaimal one-sided spectrum (variance per Hz, $\int_0^\infty S_k\, df = \sigma_k^2$):

  $$S_k(f) = \frac{4 \sigma_k^2 L_k / V_{hub}}{(1 + 6 f L_k / V_{hub})^{5/3}}.$$

- Coherence of $u$ between two points a distance $r$ apart in the rotor plane:

  $$\mathrm{Coh}(r, f) = \exp\left(-12 \sqrt{(f r / V_{hub})^2 + (0.12\, r / L_c)^2}\right),
  \qquad L_c = 8.1 \Lambda_1.$$

  IEC specifies coherence for $u$ only; when $v$ and $w$ are generated they reuse
  this coherence (an assumption of this module, not of the standard).
- Mean profile: power law $U(z) = V_{hub} (z / z_{hub})^\alpha$ (NTM: $\alpha = 0.2$).

Synthesis (Veers 1988; as TurbSim): at each Fourier frequency $f_k = k / (n_t\, dt)$,
$k = 1 .. K$ ($K = \lfloor (n_t - 1)/2 \rfloor$; the mean and, for even $n_t$, the
Nyquist bin carry no turbulence), with $C(f_k) = L L^T$ the Cholesky factorisation of the
coherence matrix over the $N = n_y n_z$ grid points, the complex amplitude at point $j$ is

$$c_{jk} = \sqrt{2 S(f_k)\, df} \sum_m L_{jm}(f_k)\, e^{i \theta_{mk}}, \qquad
\theta_{mk} \sim U[0, 2\pi),$$

independent phases per frequency, point and component, and the fluctuation is
$u'_j(t_n) = \operatorname{Re} \sum_k c_{jk}\, e^{2 \pi i k n / n_t}$ (an inverse real
FFT). The expected cross-spectrum of points $j$, $l$ is $S(f)\, \mathrm{Coh}(r_{jl}, f)$
and the expected variance $\sum_k S(f_k)\, df$: a little below $\sigma^2$, since the
record resolves neither periods longer than $n_t\, dt$ nor frequencies above Nyquist (the
standard deviation is about 5 % below $\sigma_1$ for 10 min at 12 m/s, dt 0.1 s, hub
height 84 m). ``variance_correction = True`` rescales the discrete spectrum so that the
expected variance is exactly $\sigma_k^2$ (TurbSim's ``ScaleIEC`` serves the same
purpose, but scales each realisation instead). The field is periodic with period
$n_t\, dt$.

Everything is a pure JAX function of ``(params, key)``: ``jax.jit(generate_turbulence)``
and ``jax.vmap(generate_turbulence, in_axes=(None, 0))(params, keys)`` (many seeds in one
call; the Cholesky factors do not depend on the key and are computed once) both work,
and the field is differentiable with respect to the float parameters.

??? cite "References"

    - IEC 61400-1, "Wind turbines - Part 1: Design requirements", 3rd ed., International
      Electrotechnical Commission, 2005 (Annex B: the Kaimal spectra and coherence; class
      A+ from the 4th ed., 2019).
    - P. S. Veers, "Three-dimensional wind simulation", Sandia National Laboratories,
      SAND88-0152, 1988.
"""

from __future__ import annotations

import math

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, ArrayLike, Float, PRNGKeyArray

from .. import _validate as check
from ._fields import TurbulentField

IEC_REFERENCE_INTENSITY = {"A+": 0.18, "A": 0.16, "B": 0.14, "C": 0.12}
"""IEC 61400-1 reference turbulence intensities $I_{ref}$ by class (Ed. 3 Table 1; A+ from
Ed. 4)."""
SIGMA_RATIO = (1.0, 0.8, 0.5)
r"""$\sigma_k / \sigma_1$ for $(u, v, w)$, IEC 61400-1 Ed. 3 Table B.1."""
LENGTH_RATIO = (8.1, 2.7, 0.66)
r"""Kaimal integral scale $L_k / \Lambda_1$ for $(u, v, w)$, IEC 61400-1 Ed. 3 Table B.1."""


def _f(x):
    return jnp.asarray(x, dtype=float)


def kaimal_spectrum(
    f: ArrayLike, sigma: ArrayLike, length: ArrayLike, mean_speed: ArrayLike
) -> Float[Array, "..."]:
    r"""One-sided Kaimal spectrum (IEC 61400-1 Ed. 3 Annex B).

    $$S(f) = \frac{4 \sigma^2 L / V}{(1 + 6 f L / V)^{5/3}}$$

    All arguments broadcast.

    Args:
        f: frequency $f$, Hz.
        sigma: standard deviation $\sigma$, m/s.
        length: integral scale $L$, m.
        mean_speed: mean speed $V$, m/s.

    Returns:
        $S(f)$, (m/s)^2/Hz, the broadcast shape.
    """
    tau = _f(length) / _f(mean_speed)
    return 4.0 * _f(sigma) ** 2 * tau / (1.0 + 6.0 * _f(f) * tau) ** (5.0 / 3.0)


def iec_coherence(
    f: ArrayLike, r: ArrayLike, mean_speed: ArrayLike, coherence_length: ArrayLike
) -> Float[Array, "..."]:
    r"""IEC exponential coherence (IEC 61400-1 Ed. 3 Annex B).

    $$\mathrm{Coh}(r, f) = \exp\left(-12 \sqrt{(f r / V)^2 + (0.12\, r / L_c)^2}\right)$$

    All arguments broadcast; 1 at $r = 0$ (with a finite gradient).

    Args:
        f: frequency $f$, Hz.
        r: separation $r$, m.
        mean_speed: mean speed $V$, m/s.
        coherence_length: coherence scale $L_c$, m.

    Returns:
        The coherence, the broadcast shape.
    """
    r = _f(r)
    a = _f(f) * r / _f(mean_speed)
    b = 0.12 * r / _f(coherence_length)
    s2 = a * a + b * b
    positive = s2 > 0
    # double where: d sqrt / d s2 is infinite at r = 0, where the coherence is 1
    return jnp.where(positive, jnp.exp(-12.0 * jnp.sqrt(jnp.where(positive, s2, 1.0))), 1.0)


class TurbulenceParams(eqx.Module):
    r"""Parameters of an IEC Kaimal turbulent field on a rotor-plane grid (SI units).

    The grid has ``ny`` x ``nz`` points spanning ``width`` x ``height``, centred laterally on
    the tower ($y = 0$) and vertically on the hub height; an odd ``ny`` and ``nz`` put a
    point at the hub. Time step ``dt`` and record ``duration`` give
    $n_t$ = ``round(duration / dt)`` slices.

    Attributes:
        mean_speed: hub-height mean wind speed $V_{hub}$, m/s, > 0.
        hub_height: $z_{hub}$, m, > 0.
        width: lateral grid extent, m, > 0.
        height: vertical grid extent, m, > 0; the grid bottom ``hub_height - height/2``
            must be above the ground.
        shear_exponent: power-law exponent $\alpha$ of the mean profile, in [0, 1].
        turbulence_intensity: $\sigma_1 / V_{hub}$, in (0, 1]; ``None`` (default): from
            ``turbulence_class``.
        turbulence_class: static, IEC class ``"A+"``, ``"A"``, ``"B"`` or ``"C"`` (NTM),
            used when ``turbulence_intensity`` is ``None``.
        ny: static, grid points laterally, >= 2.
        nz: static, grid points vertically, >= 2.
        dt: static, time step, s, > 0.
        duration: static, record length, s; $n_t$ = ``round(duration/dt)`` >= 4.
        components: static, 3 (``u, v, w``, default: TurbSim's, all of which the rotor's
            inflow uses, :func:`jaxrotor.system.section_wind`) or 1 (``u`` only, the
            thesis' inflow).
        variance_correction: static; scale the discrete spectrum so the expected variance
            equals $\sigma_k^2$ exactly (see the module docstring).
        frequency_batch: static, frequencies per batch of Cholesky factorisations
            (bounds memory at ``frequency_batch`` $\times N^2$ numbers). Default: all at
            once (no loop) when $n_f N^2 \le 2^{24}$ (128 MiB), else batches of 256.

    Raises:
        InputError: a parameter out of range (``turbulence_class`` or ``components`` not
            one of its choices, a non-scalar, a grid below the ground, fewer than 4 time
            steps, ...).
    """

    mean_speed: Float[Array, ""]
    hub_height: Float[Array, ""]
    width: Float[Array, ""]
    height: Float[Array, ""]
    shear_exponent: Float[Array, ""]
    turbulence_intensity: Float[Array, ""] | None
    turbulence_class: str = eqx.field(static=True)
    ny: int = eqx.field(static=True)
    nz: int = eqx.field(static=True)
    dt: float = eqx.field(static=True)
    duration: float = eqx.field(static=True)
    components: int = eqx.field(static=True)
    variance_correction: bool = eqx.field(static=True)
    frequency_batch: int = eqx.field(static=True)

    def __init__(
        self,
        mean_speed: ArrayLike,
        *,
        hub_height: ArrayLike = 84.0,
        width: ArrayLike = 84.0,
        height: ArrayLike = 84.0,
        shear_exponent: ArrayLike = 0.2,
        turbulence_intensity: ArrayLike | None = None,
        turbulence_class: str = "A",
        ny: int = 7,
        nz: int = 7,
        dt: float = 0.05,
        duration: float = 600.0,
        components: int = 3,
        variance_correction: bool = False,
        frequency_batch: int | None = None,
    ):
        self.mean_speed = _f(mean_speed)
        self.hub_height = _f(hub_height)
        self.width = _f(width)
        self.height = _f(height)
        self.shear_exponent = _f(shear_exponent)
        self.turbulence_intensity = None if turbulence_intensity is None else _f(turbulence_intensity)
        self.turbulence_class = turbulence_class
        self.ny = ny
        self.nz = nz
        self.dt = dt
        self.duration = duration
        self.components = components
        self.variance_correction = bool(variance_correction)
        if frequency_batch is None:
            try:  # bad dt/duration/ny/nz are reported by __check_init__
                nf = max((int(round(duration / dt)) - 1) // 2, 1)
                big = nf * (int(ny) * int(nz)) ** 2 > 2**24
            except (TypeError, ValueError, ZeroDivisionError, OverflowError):
                nf, big = 1, True
            frequency_batch = 256 if big else nf
        self.frequency_batch = frequency_batch

    def __check_init__(self):
        owner = "TurbulenceParams"
        for name in ("mean_speed", "hub_height", "width", "height", "shear_exponent"):
            if np.ndim(getattr(self, name)) != 0:
                raise check.InputError(f"{owner}.{name}: must be a scalar, got shape {np.shape(getattr(self, name))}")
        check.positive(owner, "mean_speed", self.mean_speed)
        check.positive(owner, "hub_height", self.hub_height)
        check.positive(owner, "width", self.width)
        check.positive(owner, "height", self.height)
        check.in_range(owner, "shear_exponent", self.shear_exponent, 0.0, 1.0)
        if self.turbulence_intensity is None:
            check.one_of(f"{owner}.turbulence_class", self.turbulence_class, tuple(IEC_REFERENCE_INTENSITY))
        else:
            if np.ndim(self.turbulence_intensity) != 0:
                raise check.InputError(f"{owner}.turbulence_intensity: must be a scalar")
            check.positive(owner, "turbulence_intensity", self.turbulence_intensity)
            check.in_range(owner, "turbulence_intensity", self.turbulence_intensity, 0.0, 1.0)
        for name in ("ny", "nz"):
            n = getattr(self, name)
            if not isinstance(n, (int, np.integer)) or n < 2:
                raise check.InputError(f"{owner}.{name}: must be an integer >= 2, got {n!r}")
        check.one_of(f"{owner}.components", self.components, (1, 3))
        if not isinstance(self.frequency_batch, (int, np.integer)) or self.frequency_batch < 1:
            raise check.InputError(f"{owner}.frequency_batch: must be an integer >= 1, got {self.frequency_batch!r}")
        if not (isinstance(self.dt, (int, float)) and math.isfinite(self.dt) and self.dt > 0):
            raise check.InputError(f"{owner}.dt: must be a finite Python float > 0, got {self.dt!r}")
        if not (isinstance(self.duration, (int, float)) and math.isfinite(self.duration) and self.duration > 0):
            raise check.InputError(f"{owner}.duration: must be a finite Python float > 0, got {self.duration!r}")
        if self.n_steps < 4:
            raise check.InputError(
                f"{owner}.duration: gives nt = round(duration/dt) = {self.n_steps} time steps, need >= 4 "
                f"(duration {self.duration!r}, dt {self.dt!r})"
            )
        if check.is_concrete((self.hub_height, self.height)):
            bottom = float(self.hub_height) - 0.5 * float(self.height)
            if not bottom > 0:
                raise check.InputError(
                    f"{owner}.height: grid bottom hub_height - height/2 = {bottom!r} m must be above "
                    f"the ground (> 0); got hub_height {float(self.hub_height)!r}, height "
                    f"{float(self.height)!r}"
                )

    # -- derived quantities ---------------------------------------------------------
    @property
    def n_steps(self) -> int:
        """Number of time slices $n_t$ = ``round(duration / dt)``."""
        return int(round(self.duration / self.dt))

    def sigma1(self) -> Float[Array, ""]:
        r"""Longitudinal standard deviation $\sigma_1$, m/s (IEC NTM or $I V_{hub}$)."""
        if self.turbulence_intensity is not None:
            return self.turbulence_intensity * self.mean_speed
        iref = IEC_REFERENCE_INTENSITY[self.turbulence_class]
        return iref * (0.75 * self.mean_speed + 5.6)

    def scale_parameter(self) -> Float[Array, ""]:
        r"""IEC turbulence scale parameter $\Lambda_1 = 0.7 \min(z_{hub}, 60)$, m."""
        return 0.7 * jnp.minimum(self.hub_height, 60.0)

    def sigmas(self) -> Float[Array, " c"]:
        """Standard deviations of the generated components, m/s, shape (c,)."""
        return self.sigma1() * jnp.asarray(SIGMA_RATIO[: self.components])

    def length_scales(self) -> Float[Array, " c"]:
        """Kaimal integral scales of the generated components, m, shape (c,)."""
        return self.scale_parameter() * jnp.asarray(LENGTH_RATIO[: self.components])

    def coherence_length(self) -> Float[Array, ""]:
        r"""IEC coherence scale $L_c = 8.1 \Lambda_1$, m."""
        return 8.1 * self.scale_parameter()

    def grid(self) -> tuple[Float[Array, " ny"], Float[Array, " nz"]]:
        """Grid coordinates ``(y, z)``, m, shapes (ny,) and (nz,)."""
        y = self.width * (jnp.arange(self.ny) / (self.ny - 1) - 0.5)
        z = self.hub_height + self.height * (jnp.arange(self.nz) / (self.nz - 1) - 0.5)
        return y, z

    def frequencies(self) -> Float[Array, " K"]:
        r"""The Fourier frequencies carrying turbulence, $f_k = k / (n_t\, dt)$,
        $k = 1 .. \lfloor (n_t - 1)/2 \rfloor$, Hz, shape (K,)."""
        nt = self.n_steps
        return jnp.arange(1, (nt - 1) // 2 + 1) / (nt * self.dt)

    def discrete_spectra(self) -> Float[Array, "c K"]:
        """One-sided spectra $S_k(f)$ used for synthesis at :meth:`frequencies`,
        (m/s)^2/Hz, shape (c, K), rescaled when ``variance_correction``."""
        f = self.frequencies()
        s = kaimal_spectrum(f[None, :], self.sigmas()[:, None], self.length_scales()[:, None], self.mean_speed)
        if self.variance_correction:
            df = 1.0 / (self.n_steps * self.dt)
            s = s * (self.sigmas() ** 2 / (jnp.sum(s, axis=1) * df))[:, None]
        return s


def generate_turbulence(params: TurbulenceParams, key: PRNGKeyArray) -> TurbulentField:
    """A seeded IEC Kaimal turbulent field (Veers' method; see the module docstring).

    Jit-able; ``jax.vmap(generate_turbulence, in_axes=(None, 0))`` over a batch of keys
    gives a batch of fields in one call.

    Args:
        params: the field parameters.
        key: a JAX PRNG key (``jax.random.key(seed)`` or ``jax.random.PRNGKey(seed)``);
            the same key gives the same field.

    Returns:
        A periodic :class:`TurbulentField` with ``params.components`` components of
        shape ``(nt, ny, nz)`` each: the mean power-law profile plus turbulence on ``u``,
        turbulence only on ``v``, ``w``; advected at ``mean_speed``; ``x_start = 0``.

    Raises:
        RuntimeError: equinox's runtime error for a non-positive mean speed, a grid below
            the ground (traced parameters) or a non-finite field.

    ??? cite "References"

        - P. S. Veers, "Three-dimensional wind simulation", Sandia National
          Laboratories, SAND88-0152, 1988.
        - IEC 61400-1, "Wind turbines - Part 1: Design requirements", 3rd ed.,
          International Electrotechnical Commission, 2005.
    """
    nt, ny, nz, nc = params.n_steps, params.ny, params.nz, params.components
    npts = ny * nz
    U = eqx.error_if(params.mean_speed, ~(params.mean_speed > 0), "TurbulenceParams.mean_speed: must be > 0")
    y, z = params.grid()
    z = eqx.error_if(z, ~(z[0] > 0), "TurbulenceParams.height: the grid bottom must be above the ground")
    yy, zz = jnp.meshgrid(y, z, indexing="ij")  # (ny, nz); point j = iy * nz + iz
    pts = jnp.stack([yy.ravel(), zz.ravel()], axis=-1)
    diff = pts[:, None, :] - pts[None, :, :]
    r2 = jnp.sum(diff * diff, axis=-1)
    offdiag = ~jnp.eye(npts, dtype=bool)
    r = jnp.where(offdiag, jnp.sqrt(jnp.where(offdiag, r2, 1.0)), 0.0)  # gradient-safe at r = 0
    lc = params.coherence_length()

    freqs = params.frequencies()  # (K,)
    df = 1.0 / (nt * params.dt)
    amplitude = jnp.sqrt(2.0 * params.discrete_spectra() * df)  # (c, K)
    nf = freqs.shape[0]
    theta = jax.random.uniform(key, (nf, nc, npts), maxval=2.0 * jnp.pi)
    phasor = jnp.exp(1j * theta)  # (K, c, N)

    def factor(f):
        return jnp.linalg.cholesky(iec_coherence(f, r, U, lc))  # (N, N), lower

    if nf <= params.frequency_batch:
        # all factors at once (no loop): nf * N^2 numbers
        correlated = jnp.einsum("kjm,kcm->kcj", jax.vmap(factor)(freqs), phasor)
    else:

        def at_frequency(args):
            f, ph = args
            return jnp.einsum("jm,cm->cj", factor(f), ph)  # (c, N)

        # batches of frequency_batch factors: memory frequency_batch * N^2
        correlated = jax.lax.map(at_frequency, (freqs, phasor), batch_size=params.frequency_batch)
    coeff = amplitude.T[:, :, None] * correlated  # (K, c, N)
    nbins = nt // 2 + 1
    spec = jnp.zeros((nbins, nc, npts), dtype=coeff.dtype)
    spec = spec.at[1 : nf + 1].set(0.5 * nt * coeff)
    fluct = jnp.fft.irfft(spec, n=nt, axis=0)  # (nt, c, N)
    fluct = eqx.error_if(
        fluct,
        ~jnp.all(jnp.isfinite(fluct)),
        "generate_turbulence: non-finite field (coherence matrix not positive definite?)",
    )
    fluct = jnp.transpose(fluct, (1, 0, 2)).reshape(nc, nt, ny, nz)
    profile = U * (z / params.hub_height) ** params.shear_exponent  # (nz,)
    mean = jnp.zeros((nc, 1, 1, nz)).at[0, 0, 0].set(profile)
    return TurbulentField(
        fluct + mean,
        params.dt,
        y[0],
        params.width / (ny - 1),
        z[0],
        params.height / (nz - 1),
        U,
        reference_height=params.hub_height,
        x_start=0.0,
        periodic=True,
    )
