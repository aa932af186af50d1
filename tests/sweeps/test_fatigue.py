"""Fatigue and energy post-processing (jaxrotor.sweeps._fatigue): rainflow DELs of series
with known cycles, the Rayleigh weighting of wind bins, the lifetime DEL and the AEP
against closed forms."""

import numpy as np
import pytest

import jaxrotor as jr
from jaxrotor import sweeps as sw


def _cosine(amplitude, cycles, samples_per_cycle=40, mean=3.0):
    """A cosine starting and ending on a peak: ``cycles`` full cycles of range 2 A."""
    t = np.arange(cycles * samples_per_cycle + 1) / samples_per_cycle
    return t, mean + amplitude * np.cos(2 * np.pi * t)


def test_rainflow_of_a_cosine():
    _, y = _cosine(2.5, 12)
    ranges, counts = sw.rainflow_cycles(y)
    assert np.allclose(ranges, 5.0)
    assert counts.sum() == pytest.approx(12.0)


@pytest.mark.parametrize("m", [4.0, 10.0])
def test_del_of_a_pure_sine(m):
    """n cycles of range S in T s: DEL = S (n / T)^(1/m) at 1 Hz; S itself at f_eq = n / T."""
    t, y = _cosine(2.5, 12, samples_per_cycle=32)
    duration = 6.0  # the series stands for 6 s: 12 cycles at 2 Hz
    assert sw.damage_equivalent_load(y, duration, m) == pytest.approx(5.0 * (12 / duration) ** (1 / m), rel=1e-12)
    assert sw.damage_equivalent_load(y, duration, m, frequency_hz=12 / duration) == pytest.approx(5.0, rel=1e-12)


def test_del_of_two_blocks_is_the_miner_sum():
    """2.5 cycles of range 6 ending in a trough at -3, then 8 cycles of range 2 between -3
    and -1: the small ones are full cycles inside the big swing, the rest half cycles of
    the residue (5 of range 6, one of range 2): sum n S^m = 2.5 6^m + 8.5 2^m exactly."""
    _, big = _cosine(3.0, 3, mean=0.0)
    _, small = _cosine(1.0, 8, mean=-2.0)
    y = np.concatenate([big[:-20], small])
    ranges, counts = sw.rainflow_cycles(y)
    assert np.sum(counts * ranges**4) == pytest.approx(2.5 * 6.0**4 + 8.5 * 2.0**4, rel=1e-12)
    assert np.sum(counts[np.isclose(ranges, 2.0)] == 1.0) == 8
    assert sw.damage_rate(y, 10.0, 4.0) == pytest.approx((2.5 * 6.0**4 + 8.5 * 2.0**4) / 10.0, rel=1e-12)


def test_lifetime_weighting():
    bins = np.arange(4.0, 25.0, 2.0)
    w = sw.wind_bin_weights(bins, sw.IEC_MEAN_WIND_SPEED["II"])
    assert w.sum() == pytest.approx(1.0, abs=1e-14) and np.all(w > 0)
    # the raw probabilities are the Rayleigh CDF's differences over the edges 3..25 m/s
    p = sw.wind_bin_probabilities(bins, 8.5)
    assert p.sum() == pytest.approx(sw.rayleigh_cdf(25.0, 8.5) - sw.rayleigh_cdf(3.0, 8.5), rel=1e-12)
    # the Rayleigh mean is V_ave: integrate V dF
    v = np.linspace(0, 100, 200001)
    f = sw.rayleigh_cdf(v, 8.5)
    assert np.sum(0.5 * (v[1:] + v[:-1]) * np.diff(f)) == pytest.approx(8.5, rel=1e-6)
    # equal damage rates in every bin give the short-term DEL back; one bin's alone, its own
    rates = np.full((bins.size, 2), 7.0**10 * 0.5)
    assert sw.lifetime_damage_equivalent_load(rates, w, 10.0) == pytest.approx(7.0 * 0.5 ** 0.1)
    one = np.eye(bins.size)[3]
    assert sw.lifetime_damage_equivalent_load(rates, one, 10.0) == pytest.approx(7.0 * 0.5 ** 0.1)
    # the 1e7-cycle DEL over 20 years: the 1 Hz one scaled by (T / N)^(1/m)
    life = 20 * 365.25 * 86400
    assert sw.lifetime_damage_equivalent_load(rates, w, 10.0, reference_cycles=1e7, lifetime_s=life) == \
        pytest.approx(7.0 * 0.5 ** 0.1 * (life / 1e7) ** 0.1)
    # a failed seed (NaN) is left out of its bin's mean
    rates[2, 1] = np.nan
    assert sw.lifetime_damage_equivalent_load(rates, w, 10.0) == pytest.approx(7.0 * 0.5 ** 0.1)


def test_annual_energy_of_a_constant_power():
    """1 MW at every wind from 0 to far beyond: 8760 MWh times the share of the year."""
    bins = np.arange(1.0, 61.0, 1.0)
    aep = sw.annual_energy_production(bins, np.full(bins.size, 1e6), 8.5)
    # the first half bin ramps from 0 to 1 MW (the standard's P_0 = 0): a tiny share at 0.5-1 m/s
    assert aep == pytest.approx(8760e6 * (1 - 0.5 * sw.rayleigh_cdf(1.0, 8.5) - sw.rayleigh_cdf(0.5, 8.5) * 0.5),
                                rel=1e-6)


def test_bad_input_is_named():
    with pytest.raises(jr.InputError, match=r"must be finite, got nan at sample 3"):
        sw.rainflow_cycles([0.0, 1.0, 0.0, np.nan, 1.0])
    with pytest.raises(jr.InputError, match="summing to one"):
        sw.lifetime_damage_equivalent_load([1.0, 2.0], [0.5, 0.6], 10.0)
    with pytest.raises(jr.InputError, match="bin 2 has no finite damage rate"):
        sw.lifetime_damage_equivalent_load([[1.0], [np.nan]], [0.5, 0.5], 10.0)
    with pytest.raises(jr.InputError, match="no Woehler exponent known for channel 'Foo1'"):
        sw.woehler_exponent("Foo1")
    with pytest.raises(jr.InputError, match="wind bins: increasing"):
        sw.wind_bin_weights([5.0, 4.0], 8.5)
    assert sw.woehler_exponent("RootMyb2") == 10.0 and sw.woehler_exponent("RotTorq") == 4.0
