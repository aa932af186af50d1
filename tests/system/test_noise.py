"""Seeded sensor noise on written channels (``simulate --noise``): its statistics, its
reproducibility, the documented defaults and the bad input."""

import numpy as np
import pytest
import xarray as xr

from jaxrotor import system as sy
from jaxrotor._validate import InputError


@pytest.fixture(scope="module")
def clean():
    t = np.arange(20000) * 0.05
    return xr.Dataset({"RotSpeed": ("Time", 16.0 + 0.1 * np.sin(t), {"units": "rpm"}),
                       "OoPDefl1": ("Time", np.full_like(t, 1.2), {"units": "m"}),
                       "GenPwr": ("Time", np.full_like(t, 1400.0), {"units": "kW"})}, coords={"Time": t})


def test_noise_statistics_and_seed(clean):
    noisy = sy.add_sensor_noise(clean, "RotSpeed=0.05,OoPDefl1=0.01", seed=7)
    for name, std in (("RotSpeed", 0.05), ("OoPDefl1", 0.01)):
        e = noisy[name].values - clean[name].values
        assert abs(e.std() / std - 1) < 0.03 and abs(e.mean()) < 4 * std / np.sqrt(e.size)
        assert noisy[name].attrs["noise_std"] == std and noisy[name].attrs["units"] == clean[name].attrs["units"]
    np.testing.assert_array_equal(noisy.GenPwr.values, clean.GenPwr.values)  # untouched
    assert noisy.attrs["noise_seed"] == 7
    again = sy.add_sensor_noise(clean, {"RotSpeed": 0.05, "OoPDefl1": 0.01}, seed=7)
    np.testing.assert_array_equal(again.RotSpeed.values, noisy.RotSpeed.values)
    other = sy.add_sensor_noise(clean, {"RotSpeed": 0.05}, seed=8)
    assert np.corrcoef(other.RotSpeed.values - clean.RotSpeed.values,
                       noisy.RotSpeed.values - clean.RotSpeed.values)[0, 1] < 0.05


def test_default_noise(clean):
    spec = sy.parse_noise("default,RotSpeed=0.05")
    assert spec["RotSpeed"] == 0.05 and spec["GenPwr"] == sy.SENSOR_NOISE["GenPwr"] == 7.5  # 0.5 % of 1.5 MW, kW
    assert set(sy.SENSOR_NOISE) <= {"RotSpeed", "GenSpeed", "GenPwr", "GenTq", "RotTorq", "RotThrust", "GenVolt",
                                    "GenCurr", *(f"{k}{j}" for k in ("OoPDefl", "IPDefl") for j in (1, 2, 3))}
    # "default" takes the channels that are written (no GenVolt without a DC generator)
    assert sy.resolve_noise("default,RotSpeed=0.05", clean.data_vars) == {"RotSpeed": 0.05, "OoPDefl1": 0.005,
                                                                          "GenPwr": 7.5}


@pytest.mark.parametrize("text, match", [
    ("RotSpeed", "each entry must be CHANNEL=STD or 'default', got 'RotSpeed'"),
    ("RotSpeed=x", "got 'RotSpeed=x'"),
    ("RotSpeed=-1", "RotSpeed: the standard deviation must be finite and >= 0, got -1"),
    ("RotSpeed=nan", "must be finite and >= 0, got nan"),
])
def test_bad_noise_text(text, match):
    with pytest.raises(InputError, match=match):
        sy.parse_noise(text, "--noise")


def test_unknown_channel(clean):
    with pytest.raises(InputError, match=r"--noise: no channel 'RotSped' in the output \(channels: RotSpeed, "):
        sy.add_sensor_noise(clean, "RotSped=0.1", owner="--noise")
    with pytest.raises(InputError, match="--noise-seed is not used without --noise"):  # the flag, as typed
        sy.Case(noise_seed=3, sources={"noise_seed": "--noise-seed"}).validate()
