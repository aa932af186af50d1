"""Control inputs: generator torque law, blade-pitch schedules and per-blade pitch offsets, the
DC generator, and a closed-loop baseline controller (torque and gain-scheduled PI pitch),
tuned by jaxrotor or read from a ROSCO ``DISCON.IN``."""

from ._baseline import (TORQUE_CATCH_UP_FREQUENCY, BaselineController, ControllerState, PitchController,
                        controller_rates, controller_wind_estimate, loop_torque, torque_command,
                        lower_pitch_limit, needs_wind_estimate, pi_gains, pi_gains_for_plant, pitch_command,
                        pitch_speed_error, torque_ceiling, torque_speed_error)
from ._discon import (DEFAULT_ACTUATOR_FREQUENCY, DEFAULT_SAMPLE_TIME, UNMODELLED_MODES, read_discon, read_discon_fields,
                      read_rosco_performance)
from ._kalman import KalmanState, KalmanWindEstimator, kalman_initial_state, kalman_rates, kalman_wind
from ._generator import (DCGenerator, DCOutputs, current_rate, current_reference, dc_generator_outputs,
                         dc_generator_torque, region2_gain_from_cp, terminal_voltage)
from ._pitch import MAX_PITCH_OFFSET_DEG, PitchOffset, PitchSchedule, with_pitch_offsets
from ._torque import generator_torque
from ._tracking import (CLAMP_RATE, DEFAULT_WIND_FILTER_FREQUENCY, TRACKING_REFERENCES, PeakShaving, SetpointSmoothing,
                        TorqueTracking, TorqueTransitions, transition_torque, transition_integral_rates, transition_limits, TRANSITION_MARGIN, peak_shaving_pitch, raw_reference_speed, raw_setpoint_shift, saturated_pi,
                        saturated_pi_integral_rate, tracked_speed, wind_estimate_rates)
from ._wind_estimator import (WindSpeedEstimator, estimated_wind, estimator_rate, estimator_torque,
                              power_coefficient_at)

__all__ = [
    "BaselineController", "CLAMP_RATE", "controller_rates", "controller_wind_estimate", "ControllerState", "current_rate", "current_reference",
    "dc_generator_outputs", "dc_generator_torque", "DCGenerator", "DCOutputs", "DEFAULT_ACTUATOR_FREQUENCY", "DEFAULT_SAMPLE_TIME",
    "DEFAULT_WIND_FILTER_FREQUENCY", "generator_torque", "loop_torque", "lower_pitch_limit", "MAX_PITCH_OFFSET_DEG",
    "needs_wind_estimate", "peak_shaving_pitch", "PeakShaving", "pi_gains", "pi_gains_for_plant", "pitch_command",
    "PitchController", "PitchOffset", "PitchSchedule", "pitch_speed_error", "raw_reference_speed",
    "raw_setpoint_shift", "UNMODELLED_MODES", "read_discon", "read_discon_fields", "read_rosco_performance", "SetpointSmoothing",
    "TRACKING_REFERENCES", "region2_gain_from_cp", "saturated_pi", "saturated_pi_integral_rate", "terminal_voltage",
    "torque_ceiling", "TORQUE_CATCH_UP_FREQUENCY", "torque_command", "torque_speed_error", "TorqueTracking", "TorqueTransitions", "transition_torque", "transition_integral_rates", "transition_limits", "TRANSITION_MARGIN", "tracked_speed", "wind_estimate_rates", "with_pitch_offsets",
    "WindSpeedEstimator", "estimated_wind", "estimator_rate", "estimator_torque", "KalmanState",
    "KalmanWindEstimator", "kalman_initial_state", "kalman_rates", "kalman_wind", "power_coefficient_at",
]
