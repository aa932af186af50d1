r"""Fatigue and energy post-processing of runs: damage-equivalent loads by rainflow counting,
their lifetime weighting over wind bins by the IEC wind-speed distribution, the power curve
and the annual energy production. NumPy on finished time series (not traced).

Rainflow counting is the ``rainflow`` package's (ASTM E1049-85, section 5.4.4: exact ranges
of the series' reversals, the residue counted as half cycles, MLife's default).

Short-term DEL of one series of duration $T$ with rainflow ranges $S_i$ and counts $n_i$:

$$ \text{DEL} = \left(\frac{\sum_i n_i S_i^m}{N_\text{eq}}\right)^{1/m}, \qquad
   N_\text{eq} = f_\text{eq}\, T, $$

$m$ the Woehler exponent of the channel's material (:data:`WOEHLER_EXPONENTS`) and
$f_\text{eq}$ = 1 Hz by default (the "1 Hz DEL" of MLife and pCrunch: the range of
$f_\text{eq} T$ cycles that do the same damage).

Lifetime DEL over wind bins $k$ (probabilities $p_k$ of the operating time, summing to one)
and seeds $j$: the damage rates averaged, then weighted,

$$ \text{DEL}_\text{life} = \left(\frac{T_\text{life}}{N_\text{ref}} \sum_k p_k
   \frac{1}{J_k}\sum_j \frac{\sum_i n_{ijk} S_{ijk}^m}{T_{jk}}\right)^{1/m}, $$

with the reference count $N_\text{ref}$ over the lifetime $T_\text{life}$ (default
$N_\text{ref} = f_\text{eq} T_\text{life}$: the lifetime 1 Hz DEL, which does not depend on
the lifetime; e.g. ``reference_cycles=1e7, lifetime_s=20 years`` for the $10^7$-cycle DEL).

Wind-speed distribution (IEC 61400-1 ed. 3, 6.3.1.1): Rayleigh with the class's annual
mean $V_\text{ave} = 0.2\, V_\text{ref}$ at hub height (class I 10, II 8.5, III 7.5 m/s),
$F(V) = 1 - \exp(-\pi (V / 2 V_\text{ave})^2)$; a bin's probability is $F$'s difference
over the bin (edges halfway between the bin centres). Annual energy (IEC 61400-12-1 ed. 2,
Eq. 11, availability 1): $\text{AEP} = N_h \sum_i [F(V_i) - F(V_{i-1})]
(P_{i-1} + P_i) / 2$ with $N_h$ = 8760 h, from $P_0 = 0$ at $V_0 = V_1 - \Delta V/2$ and
the power zero beyond the last bin (cut-out).

??? cite "References"

    - ASTM E1049-85 (2017), "Standard Practices for Cycle Counting in Fatigue Analysis".
    - IEC 61400-1 ed. 3 (2005), "Wind turbines - Part 1: Design requirements", 6.3.1.1
      and Table 1; IEC 61400-12-1 ed. 2 (2017), "Power performance measurements of
      electricity producing wind turbines", 9.3.
    - G. J. Hayman, "MLife Theory Manual for Version 1.00", NREL, 2012 (short-term and
      lifetime damage-equivalent loads).
"""

from __future__ import annotations

import numpy as np

from .. import _validate as check

#: channel name prefix -> Woehler exponent m: composite blades 10, steel (shaft, tower,
#: hub: the rotor torque and thrust) 4
WOEHLER_EXPONENTS = {"RootMxb": 10.0, "RootMyb": 10.0, "RootMzb": 10.0, "OoPDefl": 10.0, "IPDefl": 10.0,
                     "RotTorq": 4.0, "RotThrust": 4.0, "LSShftTq": 4.0, "GenTq": 4.0}

#: IEC 61400-1 ed. 3 wind turbine class -> the annual mean wind speed at hub height, m/s
IEC_MEAN_WIND_SPEED = {"I": 10.0, "II": 8.5, "III": 7.5}

HOURS_PER_YEAR = 8760.0
"""$N_h$ of IEC 61400-12-1: hours in a year."""


def woehler_exponent(channel: str) -> float:
    """The Woehler exponent of a channel (:data:`WOEHLER_EXPONENTS`, by name prefix).

    Args:
        channel: an OpenFAST channel name, e.g. ``"RootMyb1"``.

    Returns:
        m.

    Raises:
        InputError: a channel without a known material.
    """
    for prefix, m in WOEHLER_EXPONENTS.items():
        if channel.startswith(prefix):
            return m
    raise check.InputError(f"woehler_exponent: no Woehler exponent known for channel {channel!r} (known prefixes: "
                           f"{', '.join(WOEHLER_EXPONENTS)}); give m explicitly")


def rainflow_cycles(series) -> tuple[np.ndarray, np.ndarray]:
    """Rainflow ranges and counts of a series (ASTM E1049-85; the residue in half cycles).

    Args:
        series: the load history, shape (n,), finite.

    Returns:
        ``(ranges, counts)``: shape (c,) each; counts are 1 or 0.5.

    Raises:
        InputError: a series that is not 1-D, has fewer than 2 samples or is not finite.
    """
    import rainflow

    y = _series(series, "rainflow_cycles.series")
    cycles = [(r, c) for r, _mean, c, _i, _j in rainflow.extract_cycles(y)]
    if not cycles:
        return np.zeros(0), np.zeros(0)
    ranges, counts = np.asarray(cycles, float).T
    return ranges, counts


def damage_rate(series, duration_s: float, m: float) -> float:
    r"""$\sum_i n_i S_i^m / T$: the rate of Miner damage (up to the S-N curve's constant).

    Args:
        series: the load history, shape (n,).
        duration_s: $T$, s, > 0.
        m: Woehler exponent, > 0.

    Returns:
        The damage rate, (load unit)^m / s.
    """
    check.positive("damage_rate", "duration_s", duration_s)
    check.positive("damage_rate", "m", m)
    ranges, counts = rainflow_cycles(series)
    return float(np.sum(counts * ranges**m) / duration_s)


def damage_equivalent_load(series, duration_s: float, m: float, frequency_hz: float = 1.0) -> float:
    r"""The short-term DEL (module docstring): the range of $f_\text{eq} T$ cycles doing the
    series' damage.

    Args:
        series: the load history, shape (n,), any unit.
        duration_s: $T$, s (the series' length in time).
        m: Woehler exponent (:func:`woehler_exponent`).
        frequency_hz: $f_\text{eq}$, Hz (1 Hz: the 1 Hz DEL).

    Returns:
        The DEL, the series' unit.
    """
    check.positive("damage_equivalent_load", "frequency_hz", frequency_hz)
    return float((damage_rate(series, duration_s, m) / frequency_hz) ** (1.0 / m))


def lifetime_damage_equivalent_load(damage_rates, weights, m: float, *, frequency_hz: float = 1.0,
                                    reference_cycles: float | None = None, lifetime_s: float | None = None) -> float:
    r"""The lifetime DEL of per-bin damage rates (module docstring).

    Args:
        damage_rates: per bin, the damage rate of each seed (:func:`damage_rate`), shape
            (K,) or (K, J) (NaN for a failed member: left out of its bin's mean).
        weights: $p_k$, shape (K,), >= 0, summing to one (:func:`wind_bin_weights`).
        m: Woehler exponent.
        frequency_hz: $f_\text{eq}$ of the default reference count, Hz.
        reference_cycles: $N_\text{ref}$ over ``lifetime_s`` (both or neither).
        lifetime_s: $T_\text{life}$, s.

    Returns:
        The lifetime DEL, the series' unit.

    Raises:
        InputError: weights that do not sum to one, a bin without any finite damage rate,
            or only one of ``reference_cycles`` and ``lifetime_s``.
    """
    rates = np.asarray(damage_rates, float)
    rates = rates[:, None] if rates.ndim == 1 else rates
    w = np.asarray(weights, float)
    if w.shape != (rates.shape[0],) or np.any(w < 0) or abs(w.sum() - 1.0) > 1e-9:
        raise check.InputError(f"lifetime_damage_equivalent_load.weights: one per bin ({rates.shape[0]}), >= 0, "
                               f"summing to one, got {w!r}")
    good = np.isfinite(rates)
    empty = ~good.any(axis=1) & (w > 0)
    if empty.any():
        raise check.InputError(f"lifetime_damage_equivalent_load.damage_rates: bin {int(np.argmax(empty)) + 1} has no "
                               "finite damage rate (every member failed)")
    mean_rate = np.where(good, rates, 0.0).sum(axis=1) / np.maximum(good.sum(axis=1), 1)
    if (reference_cycles is None) != (lifetime_s is None):
        raise check.InputError("lifetime_damage_equivalent_load: give reference_cycles and lifetime_s together "
                               f"(got {reference_cycles!r} and {lifetime_s!r})")
    per_second = frequency_hz if reference_cycles is None else reference_cycles / lifetime_s
    return float((np.sum(w * mean_rate) / per_second) ** (1.0 / m))


def rayleigh_cdf(speed, mean_speed: float):
    r"""$F(V) = 1 - \exp(-\pi (V / 2 V_\text{ave})^2)$ (IEC 61400-1 ed. 3, Eq. 8).

    Args:
        speed: $V$, m/s, any shape.
        mean_speed: $V_\text{ave}$, m/s, > 0.

    Returns:
        $F(V)$, the shape of ``speed``.
    """
    check.positive("rayleigh_cdf", "mean_speed", mean_speed)
    v = np.maximum(np.asarray(speed, float), 0.0)
    return 1.0 - np.exp(-np.pi * (v / (2.0 * mean_speed)) ** 2)


def _edges(bins) -> np.ndarray:
    v = np.asarray(bins, float)
    if v.ndim != 1 or v.size < 1 or not np.all(np.isfinite(v)) or np.any(np.diff(v) <= 0) or v[0] <= 0:
        raise check.InputError(f"wind bins: increasing, finite and > 0 m/s, got {v!r}")
    if v.size == 1:
        return np.array([0.0, np.inf])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[max(v[0] - (mid[0] - v[0]), 0.0)], mid, [v[-1] + (v[-1] - mid[-1])]])


def wind_bin_probabilities(bins, mean_speed: float) -> np.ndarray:
    """The probability of the hub-height mean wind speed in each bin (Rayleigh, edges
    halfway between the bin centres, the outer edges as far out as the inner ones).

    Args:
        bins: the bin centres, m/s, shape (K,), increasing.
        mean_speed: $V_\\text{ave}$, m/s (:data:`IEC_MEAN_WIND_SPEED`).

    Returns:
        Shape (K,): the share of the year in each bin (their sum is the share between
        the outer edges).
    """
    return np.diff(rayleigh_cdf(_edges(bins), mean_speed))


def wind_bin_weights(bins, mean_speed: float) -> np.ndarray:
    """The lifetime weights $p_k$ of the bins: :func:`wind_bin_probabilities` normalised to
    sum to one (the operating time between the outer edges).

    Args:
        bins: the bin centres, m/s, shape (K,).
        mean_speed: $V_\\text{ave}$, m/s.

    Returns:
        Shape (K,), summing to one.
    """
    p = wind_bin_probabilities(bins, mean_speed)
    return p / p.sum()


def annual_energy_production(bins, power_w, mean_speed: float) -> float:
    """The annual energy production of a power curve, Wh (IEC 61400-12-1, module docstring).

    Args:
        bins: the bin centres, m/s, shape (K,), increasing and equally spaced for the
            standard's form (any spacing is integrated the same way).
        power_w: mean electrical power in each bin, W, shape (K,).
        mean_speed: $V_\\text{ave}$, m/s.

    Returns:
        AEP, Wh.
    """
    v = np.asarray(bins, float)
    p = np.asarray(power_w, float)
    if p.shape != v.shape or not np.all(np.isfinite(p)):
        raise check.InputError(f"annual_energy_production.power_w: one finite value per bin ({v.size}), got {p!r}")
    edges = _edges(v)
    speeds = np.concatenate([[edges[0]], v])
    power = np.concatenate([[0.0], p])
    f = rayleigh_cdf(speeds, mean_speed)
    return float(HOURS_PER_YEAR * np.sum(np.diff(f) * 0.5 * (power[1:] + power[:-1])))


def _series(series, owner: str) -> np.ndarray:
    y = np.asarray(series, float)
    if y.ndim != 1 or y.size < 2:
        raise check.InputError(f"{owner}: a 1-D series of >= 2 samples, got shape {y.shape}")
    if not np.all(np.isfinite(y)):
        i = int(np.argmax(~np.isfinite(y)))
        raise check.InputError(f"{owner}: must be finite, got {float(y[i])!r} at sample {i}")
    return y
