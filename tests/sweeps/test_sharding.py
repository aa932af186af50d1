"""A sweep's members sharded across several local devices (``jax.shard_map`` on a
``("member",)`` mesh): in a fresh interpreter with two CPU devices
(``--xla_force_host_platform_device_count=2``), three members (padded to four) give the
numbers of the same sweep on one device, and the result lies on both devices."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

import jaxrotor as jr

SCRIPT = r"""
import os, sys, json
os.environ["XLA_FLAGS"] = os.environ.get("XLA_FLAGS", "") + " --xla_force_host_platform_device_count=2"
import jax
import numpy as np
import jaxrotor as jr
from jaxrotor import system as sy
from jaxrotor.sweeps import sweep

devices = jax.local_devices()
system = sy.build_system(jr.windpact15(), wind=12.0, pitch=np.radians(15.0), n_elements=6)
y0 = sy.initial_state(system, 1.7)
speeds = np.array([11.0, 13.0, 12.0])
kw = dict(where=lambda s: s.wind.speed, dt_save=0.25)
both = sweep(system, y0, speeds, 1.0, **kw)
one = sweep(system, y0, speeds, 1.0, devices=devices[:1], **kw)
print(json.dumps(dict(
    n_devices=len(devices),
    on=sorted(str(d) for d in both.states.rotor_speed.sharding.device_set),
    shape=list(both.states.rotor_speed.shape),
    sharded=np.asarray(both.states.rotor_speed).tolist(),
    single=np.asarray(one.states.rotor_speed).tolist(),
    status=np.asarray(both.status).tolist())))
"""


def test_members_sharded_across_two_devices_match_one_device():
    env = dict(os.environ, JAX_PLATFORMS="cpu",
               PYTHONPATH=os.pathsep.join([str(Path(jr.__file__).parents[1]), os.environ.get("PYTHONPATH", "")]))
    run = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=600, env=env)
    assert run.returncode == 0, run.stderr[-3000:]
    res = json.loads(run.stdout.strip().splitlines()[-1])
    assert res["n_devices"] == 2 and len(res["on"]) == 2
    assert res["shape"] == [3, 5] and res["status"] == [0, 0, 0]  # the padding member dropped
    np.testing.assert_allclose(res["sharded"], res["single"], rtol=1e-12)
    final = np.asarray(res["sharded"])[:, -1]
    assert final[1] > final[2] > final[0]  # more wind, a faster rotor
