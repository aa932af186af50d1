"""The errors and warnings jaxrotor raises, in one hierarchy.

Every error is a :class:`JaxrotorError`; a caller (the command line, a batch driver) that
catches it catches every failure that is the input's or the model's, never a bug. Every
warning is a :class:`JaxrotorWarning`, so ``warnings.simplefilter("error", JaxrotorWarning)``
makes a run strict.

* :class:`InputError` (also a ``ValueError``): bad input data or arguments. The message
  names the field as the user wrote it (a file, line and deck field; a CLI flag; a TOML
  key; a Python argument) and the offending value.
* :class:`SimulationError` (also a ``RuntimeError``): a time integration that could not
  finish (a non-finite state, a step-size collapse, the step limit); the message says
  when, where in the state and the likely cause.
* :class:`PlausibilityWarning`: an input value that is possible but unusual for its kind
  (a deck value outside the range seen in real turbines).
* :class:`ValidityWarning`: a run that went outside the model's range of validity (tip
  deflection, tip Mach number, overspeed); the run's result is still returned.
* :class:`ControlWarning`: a controller input that jaxrotor replaces or does not model
  (a ROSCO ``DISCON.IN`` mode); the message names the field, its value and what is used.
* :class:`UndefinedCoefficientsWarning`: an operating point without wind, whose rotor
  coefficients are undefined.
"""

from __future__ import annotations


class JaxrotorError(Exception):
    """Base class of every error jaxrotor raises for bad input or a failed run."""


class InputError(JaxrotorError, ValueError):
    """Bad input data. The message names the owner, the field and the offending value."""


class SimulationError(JaxrotorError, RuntimeError):
    """The time integration did not reach the end (non-finite state, step-size collapse,
    step limit); the message says when, which state component and the likely cause."""


class JaxrotorWarning(UserWarning):
    """Base class of every warning jaxrotor emits."""


class PlausibilityWarning(JaxrotorWarning):
    """An input value that is possible but unusual (outside the range of real turbines)."""


class ValidityWarning(JaxrotorWarning):
    """A run left the model's range of validity (large deflection, tip Mach, overspeed)."""


class ControlWarning(JaxrotorWarning):
    """A controller input that jaxrotor replaces or does not model (the message names the
    field, its value and what is used instead)."""


class PerformanceWarning(JaxrotorWarning):
    """A setting that is honoured, but more slowly than it should be (e.g. a tabulated
    solver built for other blade sections: the bracket then solves instead)."""


class UndefinedCoefficientsWarning(JaxrotorWarning):
    """An operating point without wind: the rotor coefficients are undefined (NaN)."""


__all__ = [
    "InputError", "JaxrotorError", "JaxrotorWarning", "PerformanceWarning", "PlausibilityWarning", "SimulationError",
    "UndefinedCoefficientsWarning", "ValidityWarning",
]
