"""``jaxrotor modes``: rotating-blade flap and edge frequencies (and a Campbell PNG)."""

from __future__ import annotations

import json

import numpy as np

from .._settings import Setting, value
from . import _common as c

HELP = "blade natural frequencies (flap, edge) at a rotor speed"

RPM = c.CASE["rpm"].with_(default=20.3, minimum=0.0, help="rotor speed (the frequencies depend on its magnitude "
                                                          "only: give it >= 0)")
PITCH = c.CASE["pitch"].with_(default=0.0)
N_MODES = Setting("n_modes", int, "flap and edge modes to print", default=3, minimum=1, maximum=20,
                  flag_aliases=("--modes",), key="")
N_ELEMENTS = c.CASE["n_elements"]
THESIS = Setting("thesis", bool, "the thesis' model: midpoint properties, no in-plane softening", default=False,
                 key="")
CAMPBELL = Setting("campbell", str, "also write a Campbell diagram to this PNG (0 to 1.5 x rpm, 1P/3P/6P lines)",
                   metavar="PNG", key="")
SETTINGS = (RPM, PITCH, N_MODES, N_ELEMENTS, *c.TURBINE_SETTINGS, THESIS, CAMPBELL, c.JSON)


def add_arguments(parser) -> None:
    """Add the flags of ``jaxrotor modes``.

    Args:
        parser: the command's parser.
    """
    c.add_all(parser, SETTINGS)


def run(args) -> int:
    """Eigen-analysis of the rotating blade; the Campbell diagram on request.

    Args:
        args: the parsed arguments.

    Returns:
        The exit status, 0.
    """
    from ..structure import StructureOptions, blade_modes_summary

    turbine = c.turbine(args)
    rpm, pitch, n_modes, n_elements = (value(args, s) for s in (RPM, PITCH, N_MODES, N_ELEMENTS))
    thesis = value(args, THESIS)
    opts = StructureOptions.thesis() if thesis else StructureOptions()
    sampling = "midpoint" if thesis else "mean"
    out = blade_modes_summary(turbine, rpm, pitch=np.radians(pitch), n_modes=n_modes, n_elements=n_elements,
                              options=opts, sampling=sampling)
    out["classification"] = "each mode is called flap or edge by its dominant share of modal kinetic energy"
    png = value(args, CAMPBELL)
    if png:
        from ..structure import build_rotor_model, campbell, plot_campbell

        model = build_rotor_model(turbine, n_elements, opts, sampling=sampling)
        speeds = np.linspace(0.0, max(1.5 * rpm, 1.0), 50) * np.pi / 30.0
        data = campbell(model, speeds, pitch=np.radians(pitch), n_modes=n_modes)
        out["campbell_png"] = str(plot_campbell(data, png, title=f"{turbine.name}: Campbell diagram"))
    if value(args, c.JSON):
        print(json.dumps(out))
        return 0
    print(f"{turbine.name}: blade natural frequencies at {rpm:g} rpm, pitch {pitch:g} deg "
          f"({n_elements} elements, gravity off)")
    for i, (f, e) in enumerate(zip(out["flap_hz"], out["edge_hz"]), 1):
        print(f"  mode {i}: flap {f:8.4f} Hz   edge {e:8.4f} Hz")
    print("  (mixed modes are classified by their dominant direction)")
    if png:
        print(f"  wrote {out['campbell_png']}")
    return 0
