"""What users do with a model, on top of :mod:`jaxrotor.system`: gradient-based fault
identification from measured signals (:func:`identify`), with the Fisher information and
Cramer-Rao bounds of the identified parameters, and the rotor-effective wind speed of a
record (:func:`rotor_effective_wind`), which stands in for a turbulent field nobody knows."""

from ._fault_models import FAULT_MODELS, FaultModel, IceModel, StiffnessModel
from ._forward import SINGLE_CPU_NOTE, IdentificationProblem, model_signals
from ._identify import Identification, IdentifySettings, identification_problem, identify, identify_settings
from ._record import CHANNELS, DEFAULT_NOISE_STD, DEFAULT_SIGNALS, measured_signals
from ._whitening import whitening_filter
from ._wind_estimate import revolution_average, rotor_effective_wind

__all__ = [
    "CHANNELS", "DEFAULT_NOISE_STD", "DEFAULT_SIGNALS", "FAULT_MODELS", "FaultModel", "IceModel", "Identification", "IdentificationProblem",
    "IdentifySettings", "SINGLE_CPU_NOTE", "StiffnessModel", "identification_problem", "identify",
    "identify_settings", "measured_signals", "model_signals", "revolution_average", "rotor_effective_wind", "whitening_filter",
]
