"""Batched runs and their post-processing.

* :func:`sweep`: one simulation per value of a parameter, in one call (:mod:`._batch`).
* :func:`run_load_cases`: IEC DLC 1.2-style sweeps over wind bins, shear exponents and
  turbulence seeds with the baseline controller, their per-bin statistics, DELs and AEP
  (:mod:`._loadcases`).
* Fatigue and energy: rainflow damage-equivalent loads, their lifetime weighting over wind
  bins by the IEC Rayleigh distribution, the annual energy production (:mod:`._fatigue`).
* CPU cores for the sweep's worker processes: a core of its own each (:mod:`._workers`).
"""

from ._batch import METHODS, sweep
from ._loadcases import (CUT_IN, CUT_OUT, DEL_CHANNELS, LOAD_CASE_TOLERANCES, SERIES, LoadCaseSettings, Member, bin_table,
                          lifetime_summary, load_case_settings, members, run_load_cases)
from ._fatigue import (HOURS_PER_YEAR, IEC_MEAN_WIND_SPEED, WOEHLER_EXPONENTS, annual_energy_production,
                       damage_equivalent_load, damage_rate, lifetime_damage_equivalent_load, rainflow_cycles,
                       rayleigh_cdf, wind_bin_probabilities, wind_bin_weights, woehler_exponent)
from ._workers import LOCK_DIR, can_pin, claim_cores, lock_dir, pin_threads

__all__ = ["CUT_IN", "CUT_OUT", "DEL_CHANNELS", "LOAD_CASE_TOLERANCES", "SERIES", "LoadCaseSettings", "Member", "bin_table",
           "lifetime_summary", "load_case_settings", "members", "run_load_cases", "HOURS_PER_YEAR", "IEC_MEAN_WIND_SPEED", "METHODS", "WOEHLER_EXPONENTS", "annual_energy_production",
           "damage_equivalent_load", "damage_rate", "lifetime_damage_equivalent_load", "rainflow_cycles",
           "rayleigh_cdf", "sweep", "wind_bin_probabilities", "wind_bin_weights", "woehler_exponent",
           "LOCK_DIR", "can_pin", "claim_cores", "lock_dir", "pin_threads"]
