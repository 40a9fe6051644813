"""bondlab.compare: model fidelity, parameter sweeps, calibration against experiments.

* :mod:`~bondlab.compare.fidelity` — the cheapest adequate model for a scene, and why;
* :mod:`~bondlab.compare.sweep` — v vs w, v vs Ea, ... over a process pool or Dask, cached;
* :mod:`~bondlab.compare.calibrate` — fit declared free parameters (the Ea offset) with
  uncertainties and residuals;
* :mod:`~bondlab.compare.comparison` — EXPERIMENTS.toml → :class:`Comparison`.
"""

from bondlab.compare.calibrate import CalibrationResult, FreeParameter, Measurement, calibrate
from bondlab.compare.comparison import (
    Comparison,
    ComparisonSpec,
    compare,
    load_comparison,
    measurements_from_samples,
)
from bondlab.compare.executor import InlineExecutor, open_executor
from bondlab.compare.fidelity import (
    FIDELITY_RULES,
    FidelityChoice,
    FidelityRule,
    choose_model,
    predict_scene,
    rules_table,
    scene_features,
)
from bondlab.compare.sweep import cache_key, run_point, sweep

__all__ = [
    "FIDELITY_RULES",
    "CalibrationResult",
    "Comparison",
    "ComparisonSpec",
    "FidelityChoice",
    "FidelityRule",
    "FreeParameter",
    "InlineExecutor",
    "Measurement",
    "cache_key",
    "calibrate",
    "choose_model",
    "compare",
    "load_comparison",
    "measurements_from_samples",
    "open_executor",
    "predict_scene",
    "rules_table",
    "run_point",
    "scene_features",
    "sweep",
]
