"""The bundled WindPACT 1.5 MW baseline turbine (OpenFAST r-test CertTest 13 deck)."""

from __future__ import annotations

import functools
from importlib import resources
from pathlib import Path

from ._model import Turbine
from ._openfast import load_openfast


def windpact15_path() -> Path:
    """The folder of the bundled WindPACT 1.5 MW files.

    Returns:
        The folder; its ``openfast/WP_VSP_WTurb`` and ``openfast/WP_Baseline`` hold the
        OpenFAST deck.
    """
    return Path(str(resources.files("jaxrotor") / "data" / "windpact15"))


@functools.lru_cache(maxsize=2)
def windpact15(polar_smoothing: str = "linear") -> Turbine:
    """The bundled WindPACT 1.5 MW baseline turbine.

    3 blades, tip radius 35 m, hub radius 1.75 m, 17 AeroDyn sections, 21 ElastoDyn
    stations, simple variable-speed torque law. Loaded once from the package data (works
    from an installed wheel) and cached: the returned pytree is immutable.

    Args:
        polar_smoothing: ``"linear"`` or ``"ccblade"`` (for comparisons with CCBlade); see
            :func:`load_openfast`.

    Returns:
        The :class:`Turbine`, named ``"WindPACT-1.5MW"``.
    """
    fst = windpact15_path() / "openfast" / "WP_VSP_WTurb" / "WP_VSP_WTurb.fst"
    return load_openfast(fst, name="WindPACT-1.5MW", polar_smoothing=polar_smoothing)
