"""The time loop: a problem, its stepper and a controller that runs it (py-pde style).

A :class:`~bondlab.sim.discrete.DiscreteProblem` is advanced by a stepper
(:class:`~bondlab.sim.solvers.BDF2Stepper`); the :class:`Controller` calls the stepper up
to the end time and, after every accepted step, a
:class:`~bondlab.sim.trackers.TrackerCollection`. The trackers answer with typed events:
a :class:`~bondlab.sim.trackers.Stop` ends the run, a
:class:`~bondlab.sim.trackers.Regrid` makes the controller build a new problem (the
``regrid`` callback) and move the state and the step history onto it
(:func:`~bondlab.sim.discrete.remap_state`, the gap as a cubic spline along x).

Examples
--------
>>> from bondlab.params import load_scene
>>> from bondlab.sim.grid import front_zone_grid
>>> from bondlab.sim.problem import BondingProblem1D
>>> from bondlab.sim.solvers import BDF2Stepper, StepperOptions
>>> from bondlab.sim.trackers import FrontTracker, TrackerCollection
>>> scene = load_scene("thesis_beam_1d")
>>> problem = BondingProblem1D(scene, front_zone_grid(0.2, 1e-4, 0.05))
>>> stepper = BDF2Stepper(problem, problem.initial_state(), StepperOptions(rtol=1e-4))
>>> front = FrontTracker()
>>> run = Controller(stepper, TrackerCollection([front])).run(0.05)
>>> run.stop, run.t_s, run.regrids
(None, 0.05, 0)
>>> bool(front.data["x_front_m"].iloc[-1] > front.data["x_front_m"].iloc[0])
True
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from bondlab.errors import SolverError
from bondlab.sim.discrete import DiscreteProblem, remap_state
from bondlab.sim.trackers import Regrid, SimState, Stop, TrackerCollection

__all__ = ["Controller", "ControllerRun", "Regrid", "Stop"]


@dataclass
class ControllerRun:
    """How a controlled run ended.

    Attributes
    ----------
    stop : Stop or None
        The event that ended the run early; None when it reached the end time.
    t_s : float
        The last time reached, s.
    y : ndarray
        The last state.
    problem : DiscreteProblem
        The problem of the last state (a new one after every regrid).
    regrids : int
        Fine-zone moves or extensions.
    wall_s : float
        Wall time of the loop, s.
    """

    stop: Stop | None
    t_s: float
    y: np.ndarray
    problem: DiscreteProblem
    regrids: int
    wall_s: float

    @property
    def reason(self) -> str | None:
        """The stop reason (``"reached_end"``, ``"stopped"``) or None."""
        return self.stop.reason if self.stop else None


class Controller:
    """Advances a stepper to an end time, calling trackers and acting on their events.

    Parameters
    ----------
    stepper : BDF2Stepper
        Holds the problem (``stepper.problem``), the state and the step history.
    trackers : TrackerCollection
    regrid : callable, optional
        ``regrid(problem, event) -> new problem`` for a :class:`Regrid` event; without it a
        regrid request is a :class:`SolverError`.
    """

    def __init__(self, stepper, trackers: TrackerCollection,
                 regrid: Callable[[DiscreteProblem, Regrid], DiscreteProblem] | None = None):
        self.stepper, self.trackers, self.regrid = stepper, trackers, regrid

    def _apply_regrid(self, event: Regrid) -> None:
        if self.regrid is None:
            raise SolverError("a tracker asked for a regrid the controller cannot make",
                              {"front_m": event.front_m})
        old = self.stepper.problem
        new = self.regrid(old, event)
        # the gap as a cubic spline: a linear remap puts bending energy into the kinks
        self.stepper.remap(lambda y: remap_state(y, old, new, along="cubic"))
        self.stepper.problem = new

    def run(self, t_end: float) -> ControllerRun:
        """Step until ``t_end`` or a :class:`Stop` event.

        Every tracker is initialised on the start state and finalised on the last one,
        also when the stepper fails (the :class:`SolverError` then propagates).

        Parameters
        ----------
        t_end : float
            End time, s.

        Returns
        -------
        ControllerRun
        """
        stepper = self.stepper
        self.trackers.initialize(SimState(stepper.t, stepper.y, stepper.problem))
        stop, regrids = None, 0
        t_start = time.perf_counter()
        try:
            while stepper.t < t_end - 1e-12:
                stepper.step(t_end)
                events = self.trackers.handle(SimState(stepper.t, stepper.y, stepper.problem))
                stop = next((e for e in events if isinstance(e, Stop)), None)
                if stop is not None:
                    break
                request = next((e for e in events if isinstance(e, Regrid)), None)
                if request is not None:
                    self._apply_regrid(request)
                    regrids += 1
        finally:
            self.trackers.finalize(SimState(stepper.t, stepper.y, stepper.problem))
        return ControllerRun(stop, float(stepper.t), stepper.y, stepper.problem, regrids,
                             time.perf_counter() - t_start)
