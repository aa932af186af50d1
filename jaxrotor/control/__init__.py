"""Control inputs: generator torque law, blade-pitch schedules and per-blade pitch offsets, the
DC generator, and a closed-loop baseline controller (torque and gain-scheduled PI pitch),
tuned by jaxrotor or read from a ROSCO ``DISCON.IN``."""

from ._baseline import (BaselineController, ControllerState, PitchController, controller_rates, loop_torque,
                        pi_gains, pi_gains_for_plant, pitch_command)
from ._discon import DEFAULT_ACTUATOR_FREQUENCY, read_discon, read_discon_fields
from ._generator import (DCGenerator, DCOutputs, current_rate, current_reference, dc_generator_outputs,
                         dc_generator_torque, region2_gain_from_cp, terminal_voltage)
from ._pitch import MAX_PITCH_OFFSET_DEG, PitchOffset, PitchSchedule, with_pitch_offsets
from ._torque import generator_torque

__all__ = [
    "BaselineController", "controller_rates", "ControllerState", "current_rate", "current_reference",
    "dc_generator_outputs", "dc_generator_torque", "DCGenerator", "DCOutputs", "DEFAULT_ACTUATOR_FREQUENCY",
    "generator_torque", "loop_torque", "MAX_PITCH_OFFSET_DEG", "pi_gains", "pi_gains_for_plant", "pitch_command",
    "PitchController", "PitchOffset", "PitchSchedule", "read_discon", "read_discon_fields",
    "region2_gain_from_cp", "terminal_voltage", "with_pitch_offsets",
]
