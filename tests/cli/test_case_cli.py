"""TOML case files and the ``jaxrotor simulate`` / ``jaxrotor modes`` commands."""

import json

import numpy as np
import pytest

import jaxrotor as jr
from jaxrotor.cli import main
from jaxrotor.system import read_netcdf
from jaxrotor.system import Case, read_case


def test_case_file_roundtrip(tmp_path):
    p = tmp_path / "case.toml"
    p.write_text(
        'wind = 12.0\npitch = 7.5\nt_final = 30.0\n[wind]\nshear_exponent = 0.2\n'
        '[switches]\ngravity = false\n[[faults]]\nkind = "ice"\nblade = 3\nelement = 6\nfactor = 2.0\n'
    )
    with pytest.raises(jr.InputError, match="case.toml: not valid TOML"):
        read_case(p)  # "wind" twice (a number and a table)
    p.write_text(
        'pitch = 7.5\nt_final = 30.0\n[wind]\nspeed = 12.0\nshear_exponent = 0.2\n'
        '[switches]\ngravity = false\n[[faults]]\nkind = "ice"\nblade = 3\nelement = 6\nfactor = 2.0\n'
    )
    case = read_case(p)
    assert case.wind_speed == 12.0 and case.pitch == 7.5 and case.shear_exponent == 0.2
    assert case.gravity is False and case.faults[0].element == 6 and case.faults[0].blade == 3


def test_case_errors_name_the_key(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("wind_sped = 12.0\n")
    with pytest.raises(jr.InputError, match="bad.toml:1: wind_sped: unknown key"):
        read_case(p)
    with pytest.raises(jr.InputError, match=r"Case.wind_speed: must be in \[0, 100\] m/s, got -1 m/s"):
        Case(wind_speed=-1.0).validate()
    with pytest.raises(jr.InputError, match="Case.shear_exponent"):
        Case(shear_exponent=1.5).validate()
    with pytest.raises(jr.InputError, match="Case.t_final"):
        Case(t_final=float("nan")).validate()
    with pytest.raises(jr.InputError, match="Case.gdw_swirl = 'momentum' applies to Case.inflow_model 'gdw' only, "
                                            "got 'bemt'"):
        Case(gdw_swirl="momentum").validate()
    assert Case(gdw_swirl="momentum", inflow_model="gdw").validate().gdw_swirl == "momentum"
    with pytest.raises(jr.InputError, match="Case.gdw_min_wind = 11.0 applies to Case.inflow_model 'gdw' only"):
        Case(gdw_min_wind=11.0).validate()
    with pytest.raises(jr.InputError, match="not found"):
        read_case(tmp_path / "missing.toml")


def test_cli_simulate_json_and_files(tmp_path, capsys):
    out = tmp_path / "run"
    rc = main(["simulate", "--tmax", "4", "--rpm", "19", "--json", "--out", str(out)])
    assert rc == 0
    res = json.loads(capsys.readouterr().out)
    for key in ("rotor_speed_rpm_mean", "oop_tip_defl_m_mean", "oop_tip_defl_m_p2p", "ip_tip_defl_m_mean",
                "ip_tip_defl_m_p2p", "rot_torque_Nm_mean", "rot_thrust_N_mean", "wall_s", "output"):
        assert key in res
    assert (tmp_path / "run.png").is_file()
    ds = read_netcdf(res["output"])
    assert ds["RotSpeed"].values[-1] == pytest.approx(res["rotor_speed_rpm_mean"], rel=0.05)
    assert 18.0 < res["rotor_speed_rpm_mean"] < 21.0
    assert 0.3 < res["oop_tip_defl_m_mean"] < 1.2


def test_cli_simulate_dc_generator(tmp_path, capsys):
    """``--generator dc``: the two-way DC generator (a 1 s run) writes GenVolt and GenCurr.
    The voltage is Eq. 6.2 with the current loop's rate (I_ref - I)/tau, I_ref from the
    output speed; the current starts settled and lags its reference little; the machine's
    power balance closes at every output (shaft = friction + copper + magnetic + electrical
    = GenPwr); the mechanical energy balance, with the generator's work, closes."""
    from jaxrotor.control import DCGenerator, current_reference, generator_torque

    rc = main(["simulate", "--tmax", "1", "--rpm", "19", "--generator", "dc", "--json", "--no-plot",
               "--out", str(tmp_path / "dc")])
    assert rc == 0
    stats = json.loads(capsys.readouterr().out)
    ds = read_netcdf(stats["output"])
    assert ds["GenVolt"].attrs["units"] == "V" and ds["GenCurr"].attrs["units"] == "A"
    t = ds["Time"].values
    late = t >= t[-1] - 0.5  # the summary's window: the last half of the run
    assert stats["gen_voltage_V_mean"] == pytest.approx(float(ds["GenVolt"].values[late].mean()), rel=1e-12)
    assert stats["gen_current_A_mean"] == pytest.approx(float(ds["GenCurr"].values[late].mean()), rel=1e-12)
    turbine = jr.windpact15()
    g = DCGenerator.rated(turbine.controller)
    w, i, v = ds["GenSpeed"].values * np.pi / 30, ds["GenCurr"].values, ds["GenVolt"].values
    i_ref = np.asarray(current_reference(g, generator_torque(turbine.controller, w), w))
    di = (i_ref - i) / float(g.current_time_constant)
    r, ind, kf, kb = (float(x) for x in (g.resistance, g.inductance, g.friction, g.emf_constant))
    np.testing.assert_allclose(v, kb * w - r * i - ind * di, rtol=1e-10)
    np.testing.assert_allclose(i[0], i_ref[0], rtol=1e-12)
    assert 0 < np.max(np.abs(i_ref - i)) < 0.01 * np.max(i)
    assert 800 < v.min() and v.max() < 1100 and 900 < i.min() and i.max() < 1600
    shaft = ds["GenTq"].values * 1e3 * w
    np.testing.assert_allclose(shaft, kf * w**2 + r * i**2 + ind * i * di + v * i, rtol=1e-10)
    np.testing.assert_allclose(ds["GenPwr"].values * 1e3, v * i, rtol=1e-10)
    assert abs(ds["EnergyResid"].values[-1]) < 1e-3 * abs(ds["WorkExt"].values[-1])


def test_cli_simulate_bad_input(capsys):
    with pytest.raises(SystemExit) as err:
        main(["simulate", "--wind", "-2", "--json"])
    assert err.value.code == 2
    assert "--wind: must be in [0, 100] m/s, got -2 m/s" in capsys.readouterr().err


def test_cli_modes_json(capsys, tmp_path):
    assert main(["modes", "--rpm", "20.3", "--json", "--campbell", str(tmp_path / "campbell.png")]) == 0
    out = json.loads(capsys.readouterr().out)
    assert (tmp_path / "campbell.png").is_file() and out["campbell_png"].endswith("campbell.png")
    assert out["rpm"] == 20.3
    assert len(out["flap_hz"]) == 3 and len(out["edge_hz"]) == 3
    assert 1.2 < out["flap_hz"][0] < 1.4 and 1.8 < out["edge_hz"][0] < 2.0
    assert np.all(np.diff(out["flap_hz"]) > 0)
