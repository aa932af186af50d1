"""Control inputs: generator torque law and blade-pitch schedules."""

from ._pitch import PitchSchedule
from ._torque import generator_torque

__all__ = ["PitchSchedule", "generator_torque"]
