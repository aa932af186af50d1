"""A blade breaking during a run (thesis 6.4): one ``simulate`` call, the state carried
across the break, the lost part's loads and energy, the intact run unchanged before it,
and the case settings of ``--break``."""

import numpy as np
import pytest

from jaxrotor import system as sy
from jaxrotor._validate import InputError
from jaxrotor.structure import BrokenBlade

T_BREAK, T_END = 1.0, 3.0
RPM = np.pi / 30


@pytest.fixture(scope="module")
def runs(windpact):
    """12 m/s, pitch 15 deg, reduced model: blade 3 breaks at node 3 at 1 s (the thesis'
    case, shortened); the same turbine intact to the break."""
    kw = dict(wind=12.0, pitch=np.radians(15.0))
    broken = sy.build_system(windpact, faults=(BrokenBlade(2, 3, T_BREAK),), **kw)
    intact = sy.build_system(windpact, **kw)
    y0 = sy.initial_state(intact, 16.4 * RPM)
    sim = sy.simulate(broken, T_END, y0)
    ds = sy.to_dataset(broken, sim)
    ref = sy.simulate(intact, T_BREAK, y0)
    return broken, sim, ds, ref


def test_intact_until_the_break(runs):
    _, sim, _, ref = runs
    n = len(ref.ts)
    np.testing.assert_array_equal(np.asarray(sim.ts[:n]), np.asarray(ref.ts))
    np.testing.assert_array_equal(np.asarray(sim.states.rotor_speed[:n]), np.asarray(ref.states.rotor_speed))
    np.testing.assert_array_equal(np.asarray(sim.loads.blade_torque[:n]), np.asarray(ref.loads.blade_torque))
    assert sim.messages()[0].startswith("reached the final time (3 s")


def test_loads_and_deflection_after_the_break(runs):
    broken, sim, ds, _ = runs
    t = ds.Time.values
    before, after = (t > 0.5) & (t <= T_BREAK), t > T_BREAK + 0.5
    b1, b3 = ds.B1AeroTorq.values, ds.B3AeroTorq.values
    # the broken blade keeps its inner 6.65 m of 33.25 m: a few % of its torque
    assert b3[after].mean() < 0.08 * b3[before].mean()
    assert abs(b1[before].mean() / b3[before].mean() - 1) < 0.02  # the rotor was balanced
    # the stub barely deflects; the intact blades go on bending
    assert abs(ds.OoPDefl3.values[after]).max() < 0.01 * ds.OoPDefl1.values[after].mean()
    # sections beyond the new tip (8.4 m) carry no load and have no inflow after the break
    r = np.asarray(broken.radius)
    lost = np.flatnonzero(r > 8.4 + 1e-9)
    assert np.all(np.asarray(sim.loads.normal_load)[t > T_BREAK][:, 2, lost] == 0)
    assert np.all(np.isnan(ds[f"AB3N{lost[0] + 1:03d}AxInd"].values[t > T_BREAK]))
    assert np.all(np.isfinite(ds[f"AB3N{lost[0] + 1:03d}AxInd"].values[t <= T_BREAK]))
    assert ds.attrs["break_blade"] == 3 and ds.attrs["break_node"] == 3
    assert list(ds.data_vars) == sy.channel_names(broken)  # what --noise checks before a run


def test_state_and_energy_across_the_break(runs):
    broken, sim, ds, _ = runs
    t = ds.Time.values
    w = ds.RotSpeed.values
    i = np.flatnonzero(t > T_BREAK)[0]
    assert t[i - 1] == T_BREAK
    # the rotor speed is continuous (the lost part leaves with its own momentum): the state
    # at the break carries over, and the rotor then decelerates smoothly (the broken blade's
    # torque is gone): no step in the speed, a step in its rate
    y_b = sim.y_break
    assert float(y_b.rotor_speed) * 30 / np.pi == pytest.approx(w[i - 1], rel=1e-12)
    y_a = sy.break_state(broken, y_b)
    assert float(y_a.rotor_speed) == float(y_b.rotor_speed) and float(y_a.azimuth) == float(y_b.azimuth)
    np.testing.assert_array_equal(np.asarray(y_a.q[:2]), np.asarray(y_b.q[:2]))
    d1, d2, d0 = w[i] - w[i - 1], w[i + 1] - w[i], w[i - 1] - w[i - 2]
    assert d1 < 0 and d2 < 0 and abs(d1 - d2) < 0.3 * abs(d1) and abs(d0) < 0.1 * abs(d1)
    # the lost part's energy is accounted for: the balance closes after the break
    lost = ds.attrs["energy_lost_at_break_J"]
    assert lost > 0
    resid = np.abs(ds.EnergyResid.values)
    assert resid[t > T_BREAK].max() < 1e-3 * lost
    assert resid[t > T_BREAK].max() < 1e-4 * np.abs(ds.WorkExt.values).max()


def test_break_settings(windpact):
    case = sy.Case(t_final=10.0, faults=({"kind": "break", "blade": 3, "node": 3, "time": 5.0},))
    case.validate()
    assert sy.model_faults(case, windpact) == (BrokenBlade(2, 3, 5.0),)
    f = sy.fault_from_text("break", "3:3:5", "--break")
    assert (f.blade, f.node, f.time) == (3, 3, 5.0)
    for text, match in (("3:15:5", "node 15 is not inside the blade"), ("3:3:10", "not before the end of the run"),
                        ("4:3:5", "blade 4 does not exist")):
        case = sy.Case(t_final=10.0, faults=(sy.fault_from_text("break", text, "--break"),))
        with pytest.raises(InputError, match=match):
            sy.model_faults(case.validate(), windpact)
    with pytest.raises(InputError, match=r"--break 3:x:5: must be BLADE:NODE:TIME \(two integers and a number, 1-based\)"):
        sy.fault_from_text("break", "3:x:5", "--break")
    with pytest.raises(InputError, match="one blade break per run"):
        sy.build_system(windpact, faults=(BrokenBlade(2, 3, 1.0), BrokenBlade(1, 3, 2.0)))
