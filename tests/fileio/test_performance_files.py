"""Performance tables on disk (ROSCO, CSV, netCDF) and the ``jaxrotor`` CLI."""

import json

import jax.numpy as jnp
import numpy as np
import pytest
import xarray as xr

import jaxrotor as jr
from jaxrotor.cli import main
from jaxrotor.io import read_rosco_performance, surface_to_dataset, write_rosco_performance


@pytest.fixture(scope="module")
def small_surface(windpact):
    return jr.cp_surface(windpact, jnp.linspace(3.0, 9.0, 4), jnp.radians(jnp.array([0.0, 5.0, 10.0])))


def test_rosco_roundtrip(small_surface, tmp_path):
    path = write_rosco_performance(small_surface, tmp_path / "Cp_Ct_Cq.txt", "WindPACT")
    back = read_rosco_performance(path)
    np.testing.assert_allclose(back["pitch_deg"], [0.0, 5.0, 10.0], atol=1e-6)
    np.testing.assert_allclose(back["tsr"], small_surface.tsr, atol=1e-6)
    for k in ("cp", "ct", "cq"):
        np.testing.assert_allclose(back[k], getattr(small_surface, k), atol=1e-6)
    text = path.read_text()
    for keyword in ("Pitch angle", "TSR", "Wind speed", "Power coefficient", "Thrust coefficient", "Torque coefficient"):
        assert keyword in text  # what ROSCO's load_from_txt looks for


def test_rosco_vectors_fit_roscos_line(small_surface, tmp_path):
    """ROSCO's controller reads each vector into 1024 characters: 99 pitch angles of jaxrotor's
    tuning grid (-4 to 45 deg by 0.5) fit (6 significant digits); 400 do not, and are refused."""
    grid = jnp.radians(jnp.arange(-4.0, 45.01, 0.5))
    wide = jr.aero.CpSurface(tsr=small_surface.tsr, pitch=grid, wind_speed=small_surface.wind_speed,
                             cp=jnp.zeros((4, grid.size)), ct=jnp.zeros((4, grid.size)), cq=jnp.zeros((4, grid.size)),
                             converged=jnp.ones((4, grid.size), bool))
    path = write_rosco_performance(wide, tmp_path / "wide.txt")
    line = path.read_text().splitlines()[4]
    assert len(line) <= 1024 and len(line.split()) == 99
    np.testing.assert_allclose(read_rosco_performance(path)["pitch_deg"], np.arange(-4.0, 45.01, 0.5), atol=1e-9)
    grid = jnp.radians(jnp.linspace(-4.0, 45.0, 400))
    wider = jr.aero.CpSurface(tsr=small_surface.tsr, pitch=grid, wind_speed=small_surface.wind_speed,
                              cp=jnp.zeros((4, 400)), ct=jnp.zeros((4, 400)), cq=jnp.zeros((4, 400)),
                              converged=jnp.ones((4, 400), bool))
    with pytest.raises(jr.InputError, match="the pitch vector of 400 entries takes .* more than the 1024 ROSCO's"):
        write_rosco_performance(wider, tmp_path / "wider.txt")


def test_rosco_reader_rejects_other_files(tmp_path):
    p = tmp_path / "x.txt"
    p.write_text("# Pitch angle vector\n1 2\n# TSR vector\n3 4 x\n")
    with pytest.raises(jr.InputError, match=r"x.txt:4"):
        read_rosco_performance(p)


def test_netcdf_roundtrip(small_surface, tmp_path):
    ds = surface_to_dataset(small_surface, "WindPACT")
    ds.to_netcdf(tmp_path / "s.nc", engine="scipy")
    back = xr.open_dataset(tmp_path / "s.nc", engine="scipy")
    np.testing.assert_allclose(back["cp"].values, small_surface.cp)
    assert back["pitch"].attrs["units"] == "deg"


def test_cli_bem_json(capsys):
    assert main(["bem", "--wind", "10", "--rpm", "13.44", "--pitch", "15", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("power_W", "thrust_N", "torque_Nm", "cp", "ct", "tsr"):
        assert key in out
    assert out["power_W"] == pytest.approx(442960.4, rel=1e-5)
    assert out["tsr"] == pytest.approx(4.92602, rel=1e-5)
    assert out["power_W"] == pytest.approx(out["torque_Nm"] * 13.44 * np.pi / 30, rel=1e-12)


def test_cli_bem_table(capsys):
    assert main(["bem", "--sections"]) == 0
    out = capsys.readouterr().out
    assert "power" in out and "kW" in out and "442.96" in out
    assert out.count("\n") > 25  # 17 section rows


def test_cli_cp_surface_writes_files(tmp_path, capsys):
    stem = tmp_path / "surf"
    assert main(["cp-surface", "--tsr", "4:8:3", "--pitch", "0,4", "--out", str(stem), "--rosco", "--no-refine"]) == 0
    assert (tmp_path / "surf.csv").is_file() and (tmp_path / "surf.png").is_file()
    table = np.loadtxt(tmp_path / "surf.csv", delimiter=",", skiprows=1)
    assert table.shape == (6, 6)
    back = read_rosco_performance(tmp_path / "Cp_Ct_Cq.txt")
    np.testing.assert_allclose(back["cp"].ravel(), table[:, 2], atol=1e-6)
    assert "Cp max" in capsys.readouterr().out


def test_cli_reports_bad_input(capsys):
    with pytest.raises(SystemExit) as err:
        main(["bem", "--wind", "-3"])
    assert err.value.code == 2
    assert "--wind: must be in [0, 100] m/s, got -3 m/s" in capsys.readouterr().err
