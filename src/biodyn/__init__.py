"""biodyn: lumped-parameter biodynamic models of the human body.

Models are data (:mod:`biodyn.model`, built-ins in :mod:`biodyn.models`); analyses are functions
of a model and a parameter vector or batch: :func:`frequency_response`, :func:`modes`.
"""

from biodyn import fitting, io, model, models, results, uncertainty, vibration, walking
from biodyn._version import __version__
from biodyn.errors import (
    BiodynError,
    DataFileError,
    ModelFileError,
    ParameterError,
    UnstableModelError,
)
from biodyn.fitting.identification import FitResult, fit
from biodyn.fitting.population import PopulationResult, fit_population
from biodyn.model import Model, add_layer, load_model
from biodyn.model.control import to_control
from biodyn.model.parameters import Parameters
from biodyn.uncertainty import sensitivity
from biodyn.uncertainty.montecarlo import MonteCarloResult, MonteCarloSets, monte_carlo
from biodyn.vibration.exposure import ExposureResult, exposure, foot_acceleration, read_acceleration
from biodyn.vibration.frequency import FrequencyResponse, frequency_response
from biodyn.vibration.modal import ModalResult, modes
from biodyn.vibration.power import AbsorbedPower, absorbed_power
from biodyn.walking.api import fit_motive_forces, read_grf

__all__ = [
    "AbsorbedPower",
    "BiodynError",
    "DataFileError",
    "ExposureResult",
    "FitResult",
    "FrequencyResponse",
    "ModalResult",
    "Model",
    "ModelFileError",
    "MonteCarloResult",
    "MonteCarloSets",
    "ParameterError",
    "Parameters",
    "PopulationResult",
    "UnstableModelError",
    "__version__",
    "absorbed_power",
    "add_layer",
    "exposure",
    "fit",
    "fit_motive_forces",
    "fit_population",
    "fitting",
    "foot_acceleration",
    "frequency_response",
    "io",
    "load_model",
    "model",
    "models",
    "modes",
    "monte_carlo",
    "read_acceleration",
    "read_grf",
    "results",
    "sensitivity",
    "to_control",
    "uncertainty",
    "vibration",
    "walking",
]

#: thin layers and helpers loaded on first use (PEP 562), so that ``import biodyn`` stays light:
#: ``biodyn.plots.vibration.plot_frequency_response`` works without importing them by hand
_LAZY_SUBMODULES = frozenset({"cli", "data", "demo", "executors", "kernels", "plots", "report"})


def __getattr__(name: str) -> object:
    if name in _LAZY_SUBMODULES:
        import importlib

        return importlib.import_module(f"biodyn.{name}")
    raise AttributeError(f"module 'biodyn' has no attribute {name!r}")
