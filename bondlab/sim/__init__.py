"""The bonding-wave simulator (PHYSICS.md §3): discretisation, solvers, drivers, models."""

from bondlab.sim.models import AVAILABLE_MODELS, Prediction, predict
from bondlab.sim.result import BladeResult, SimulationResult
from bondlab.sim.run import Resolution, blade_equilibrium_1d, convergence_study_1d, simulate_1d

__all__ = [
    "AVAILABLE_MODELS",
    "BladeResult",
    "Prediction",
    "Resolution",
    "SimulationResult",
    "blade_equilibrium_1d",
    "convergence_study_1d",
    "predict",
    "simulate_1d",
]
