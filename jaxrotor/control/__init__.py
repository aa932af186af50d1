"""Control inputs: generator torque law, blade-pitch schedules and per-blade pitch offsets."""

from ._pitch import MAX_PITCH_OFFSET_DEG, PitchOffset, PitchSchedule, with_pitch_offsets
from ._torque import generator_torque

__all__ = ["MAX_PITCH_OFFSET_DEG", "PitchOffset", "PitchSchedule", "generator_torque", "with_pitch_offsets"]
