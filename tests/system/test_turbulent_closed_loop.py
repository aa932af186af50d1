"""The closed loop in turbulence for 10 minutes (issue 12's acceptance: "the closed loop
stays stable in turbulence (IEC class A) for 600 s"): the tuned baseline controller, a
seeded IEC class A Kaimal field with the three components at 14 m/s (just above rated, where
the pitch leaves fine pitch and comes back), 600 s of the default reduced model at the
load-case tolerances (:data:`jaxrotor.sweeps.LOAD_CASE_TOLERANCES`).

Stable means: the run completes; the rotor speed stays within 15 % of rated; each 100 s
block's mean speed is rated within 2 % and the two halves' means agree within 0.5 % (no
drift, no limit cycle); the power's mean is rated within 5 % (below it: the wind's dips
under rated speed, measured -3.6 %) and its peak within 15 %; the pitch stays between fine
pitch and 30 deg and works.

The run is a fresh interpreter with XLA's full optimisation: the suite's fast-compile
flags (``conftest.py``) make a long run's every step about four times slower (measured 116
against 28 s for these 600 s)."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

RATED_RPM = 20.463
RATED_KW = 1500.0

_RUN = """
import json
import numpy as np
import jaxrotor as jr
from jaxrotor import sweeps, system as sy
rtol, atol = sweeps.LOAD_CASE_TOLERANCES
case = sy.Case(wind_speed=14.0, turbulence_seed=7, controller="baseline", t_final=600.0, dt_save=0.5, rpm=20.463)
system, y0, _ = sy.system_from_case(case, jr.windpact15())
sim = sy.simulate(system, 600.0, y0, dt_save=0.5, rtol=rtol, atol=atol)
ds = sy.to_dataset(system, sim)
out = {k: np.asarray(ds[k]).tolist() for k in ("RotSpeed", "GenPwr", "BldPitch1", "Wind1VelX")}
out.update(Time=np.asarray(ds.Time).tolist(), status=int(sim.status), fine=float(np.degrees(
    float(system.controller.pitch.min_pitch))), steps=int(sim.stats["num_steps"]))
print(json.dumps(out))
"""


@pytest.fixture(scope="module")
def ten_minutes():
    flags = " ".join(f for f in os.environ.get("XLA_FLAGS", "").split()
                     if not f.startswith(("--xla_backend_optimization_level", "--xla_llvm_disable_expensive_passes")))
    env = dict(os.environ, XLA_FLAGS=flags)
    done = subprocess.run([sys.executable, "-c", _RUN], env=env, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_ten_minutes_of_class_a_turbulence_stay_stable(ten_minutes):
    r = ten_minutes
    from jaxrotor.system import RunStatus

    assert r["status"] == RunStatus.successful
    t, rpm, power, pitch = (np.asarray(r[k]) for k in ("Time", "RotSpeed", "GenPwr", "BldPitch1"))
    assert t[-1] == 600.0
    assert np.std(r["Wind1VelX"]) / 14.0 > 0.12  # class A at 14 m/s: TI = 0.16 (0.75 V + 5.6) / V = 0.18
    late = t >= 30.0
    assert np.abs(rpm[late] / RATED_RPM - 1).max() < 0.15
    blocks = [rpm[(t >= a) & (t < a + 100.0)].mean() for a in range(0, 600, 100)]
    np.testing.assert_allclose(blocks, RATED_RPM, rtol=0.02)
    assert abs(rpm[(t >= 30) & (t < 315)].mean() - rpm[t >= 315].mean()) < 0.005 * RATED_RPM
    assert power[late].mean() == pytest.approx(RATED_KW, rel=0.05) and power[late].max() < 1.15 * RATED_KW
    assert pitch[late].min() >= r["fine"] - 1e-6 and pitch.max() < 30.0
    assert pitch.max() > r["fine"] + 3.0  # the pitch loop worked
