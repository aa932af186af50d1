"""Control inputs: generator torque law and blade-pitch schedules."""

from .pitch import PitchSchedule
from .torque import generator_torque

__all__ = ["PitchSchedule", "generator_torque"]
