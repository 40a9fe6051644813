"""The bonding-wave simulator (docs/physics.md §3): discretisation, solvers, drivers, models.

A scene becomes a :class:`~bondlab.sim.discrete.DiscreteProblem` (1D or 2D), a stepper
advances it, and a :class:`~bondlab.sim.controller.Controller` runs the stepper with a
collection of trackers; the public entry points below build all of it.
"""

from bondlab.sim.models import AVAILABLE_MODELS, Prediction, predict
from bondlab.sim.result import BladeResult, SimulationResult
from bondlab.sim.run import Resolution, blade_equilibrium_1d, convergence_study_1d, simulate_1d
from bondlab.sim.run2d import blade_equilibrium_2d, simulate_2d
from bondlab.sim.wave import WaveResult, travelling_wave

__all__ = [
    "AVAILABLE_MODELS",
    "BladeResult",
    "Prediction",
    "Resolution",
    "SimulationResult",
    "WaveResult",
    "blade_equilibrium_1d",
    "blade_equilibrium_2d",
    "convergence_study_1d",
    "predict",
    "simulate_1d",
    "simulate_2d",
    "travelling_wave",
]
