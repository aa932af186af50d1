"""Settings and helpers shared by several commands: the turbine deck, the BEM options."""

from __future__ import annotations

import argparse

from .._settings import Setting, add_argument, value
from ..system import case_settings

#: the declarations of the simulation case, by name: other commands reuse them (with their
#: own defaults where they differ), so a setting has one declaration
CASE = {s.name: s for s in case_settings()}

FST, POLARS = CASE["fst"], CASE["polars"]
DRAG_IN_INDUCTION, END_NODES = CASE["drag_in_induction"], CASE["end_nodes"]
INDUCTION_SOLVER = Setting("induction_solver", str, "BEM induction solver: bracketed inflow-angle residual or the "
                           "thesis' fixed-point iteration", default="bracket", choices=("bracket", "fixed-point"),
                           flag_aliases=("--solver",), key="")
JSON = Setting("json", bool, "print one JSON object instead of the table", default=False, key="")

TURBINE_SETTINGS = (FST, POLARS)
BEM_SETTINGS = (INDUCTION_SOLVER, DRAG_IN_INDUCTION, END_NODES)


def add_all(parser: argparse.ArgumentParser, settings) -> None:
    """Add the flags of some settings to a parser.

    Args:
        parser: the command's parser.
        settings: the declarations.
    """
    for s in settings:
        add_argument(parser, s)


def turbine(args: argparse.Namespace, fst: str | None = None, polars: str | None = None):
    """The turbine of the command: the ``--fst`` deck or the bundled WindPACT 1.5 MW.

    Args:
        args: the parsed arguments.
        fst: the deck (default: ``--fst``).
        polars: the polar smoothing (default: ``--polars``).

    Returns:
        The :class:`jaxrotor.Turbine`.
    """
    from ..turbine import load_openfast, windpact15

    fst = value(args, FST) if fst is None else fst
    polars = value(args, POLARS) if polars is None else polars
    if fst:
        return load_openfast(fst, polar_smoothing=polars)
    return windpact15(polars)


def bem_options(args: argparse.Namespace):
    """The BEM options and induction solver from the BEM flags.

    Args:
        args: the parsed arguments.

    Returns:
        ``(BEMOptions, induction solver)``.
    """
    from ..aero import BEMOptions, FixedPointInduction, InflowAngleBracket

    options = BEMOptions(drag_in_induction=value(args, DRAG_IN_INDUCTION), end_nodes=value(args, END_NODES))
    solver = {"bracket": InflowAngleBracket(), "fixed-point": FixedPointInduction()}[value(args, INDUCTION_SOLVER)]
    return options, solver
