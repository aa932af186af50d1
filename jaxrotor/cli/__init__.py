"""The ``jaxrotor`` command line: one module per command, flags generated from the
setting declarations (:mod:`jaxrotor._settings`).

Commands (``jaxrotor <command> --help`` for the flags):

* ``simulate``: the coupled aeroelastic time simulation (the main job): netCDF, PNG,
  summary table or ``--json`` (:mod:`jaxrotor.cli.simulate`).
* ``bem``: steady BEM at one operating point (:mod:`jaxrotor.cli.bem`).
* ``cp-surface``: Cp/Ct/Cq over a TSR x pitch grid: CSV or netCDF, a PNG contour plot
  and optionally ROSCO's ``Cp_Ct_Cq.txt`` (:mod:`jaxrotor.cli.cp_surface`).
* ``modes``: blade flap/edge natural frequencies at a rotor speed, a Campbell diagram
  (:mod:`jaxrotor.cli.modes`).
* ``identify``: which blade carries which fault (ice, stiffness loss, pitch offset, point
  mass), where and how large,
  from a measured record, by gradient descent through the simulation
  (:mod:`jaxrotor.cli.identify`).

Angles and rotor speeds are in degrees and rpm here, at the edge; the API uses radians
and rad/s. Bad input never reaches the user as a traceback: every error of the project
(:class:`jaxrotor.JaxrotorError`) is one line on stderr, exit status 2 for bad input and 1
for a run that failed.
"""

from ._main import COMMANDS, build_parser, main, settings_markdown

__all__ = ["COMMANDS", "build_parser", "main", "settings_markdown"]
