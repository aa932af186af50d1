"""Control inputs: generator torque law, blade-pitch schedules and the DC generator."""

from ._generator import (DCGenerator, DCOutputs, current_rate, current_reference, dc_generator_outputs,
                         dc_generator_torque, region2_gain_from_cp, terminal_voltage)
from ._pitch import PitchSchedule
from ._torque import generator_torque

__all__ = ["DCGenerator", "DCOutputs", "PitchSchedule", "current_rate", "current_reference", "dc_generator_outputs",
           "dc_generator_torque", "generator_torque", "region2_gain_from_cp", "terminal_voltage"]
