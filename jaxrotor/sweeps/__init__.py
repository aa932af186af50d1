"""Batched runs and their post-processing.

* :func:`sweep`: one simulation per value of a parameter, in one call (:mod:`._batch`).
* Fatigue and energy: rainflow damage-equivalent loads, their lifetime weighting over wind
  bins by the IEC Rayleigh distribution, the annual energy production (:mod:`._fatigue`).
"""

from ._batch import METHODS, sweep
from ._fatigue import (HOURS_PER_YEAR, IEC_MEAN_WIND_SPEED, WOEHLER_EXPONENTS, annual_energy_production,
                       damage_equivalent_load, damage_rate, lifetime_damage_equivalent_load, rainflow_cycles,
                       rayleigh_cdf, wind_bin_probabilities, wind_bin_weights, woehler_exponent)

__all__ = ["HOURS_PER_YEAR", "IEC_MEAN_WIND_SPEED", "METHODS", "WOEHLER_EXPONENTS", "annual_energy_production",
           "damage_equivalent_load", "damage_rate", "lifetime_damage_equivalent_load", "rainflow_cycles",
           "rayleigh_cdf", "sweep", "wind_bin_probabilities", "wind_bin_weights", "woehler_exponent"]
