"""Trackers observe a running simulation (in the style of py-pde's trackers).

A tracker is called after accepted time steps, on its own schedule (``interval`` in
simulated seconds; ``None`` means every step). ``handle`` may return an event for the
controller (:class:`bondlab.sim.controller.Controller`): :class:`Stop` ends the run,
:class:`Regrid` asks for a new fine zone.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from bondlab.sim.discrete import DiscreteProblem
from bondlab.sim.grid import FineZonePolicy

__all__ = [
    "Event",
    "FrontTracker",
    "LinesTracker",
    "ProfileTracker",
    "ProgressTracker",
    "Regrid",
    "RegridTracker",
    "SimState",
    "Stop",
    "StopTracker",
    "Tracker",
    "TrackerCollection",
]

#: Why a run stopped early: the front reached the far edge, or it came to rest.
STOP_REASONS = ("reached_end", "stopped")


@dataclass(frozen=True)
class Stop:
    """Event: end the run.

    Attributes
    ----------
    reason : str
        One of :data:`STOP_REASONS`.
    """

    reason: str

    def __post_init__(self):
        if self.reason not in STOP_REASONS:
            raise ValueError(f"stop reason {self.reason!r} is not one of {STOP_REASONS}")


@dataclass(frozen=True)
class Regrid:
    """Event: the front (at ``front_m``) nears the end of the fine zone; move or extend it."""

    front_m: float


Event = Stop | Regrid


@dataclass
class SimState:
    """What trackers see: time, state vector and the problem (for the grid and gap)."""

    t: float
    y: np.ndarray
    problem: DiscreteProblem
    _front: float | None = field(default=None, repr=False)

    @property
    def gap(self) -> np.ndarray:
        return self.y.reshape(-1, 3)[:, 0] - self.problem.s

    @property
    def pressure(self) -> np.ndarray:
        return self.y.reshape(-1, 3)[:, 2]

    @property
    def front(self) -> float:
        if self._front is None:
            self._front = self.problem.leading_front(self.gap)
        return self._front


class Tracker:
    """Base class: override :meth:`handle` (and optionally the others)."""

    interval: float | None = None

    def __init__(self, interval: float | None = None):
        self.interval = interval
        self._next = 0.0

    def due(self, t: float) -> bool:
        if self.interval is None:
            return True
        if t + 1e-12 >= self._next:
            self._next = t + self.interval
            return True
        return False

    def initialize(self, state: SimState) -> None:
        """Called once before the first step."""

    def handle(self, state: SimState) -> Event | None:
        """Called on schedule; return an event for the controller, or None."""
        return None

    def finalize(self, state: SimState) -> None:
        """Called once after the last step."""


class TrackerCollection:
    """Trackers called in order; the controller sees the events they return.

    Parameters
    ----------
    trackers : iterable of Tracker
    """

    def __init__(self, trackers=()):
        self.trackers: list[Tracker] = list(trackers)

    def append(self, tracker: Tracker) -> None:
        """Add a tracker, called after the others."""
        self.trackers.append(tracker)

    def initialize(self, state: SimState) -> None:
        """Every tracker's :meth:`Tracker.initialize`."""
        for tr in self.trackers:
            tr.initialize(state)

    def handle(self, state: SimState) -> list[Event]:
        """Call the trackers that are due; their events, in tracker order."""
        events = []
        for tr in self.trackers:
            if tr.due(state.t):
                event = tr.handle(state)
                if event is not None:
                    events.append(event)
        return events

    def finalize(self, state: SimState) -> None:
        """Every tracker's :meth:`Tracker.finalize`."""
        for tr in self.trackers:
            tr.finalize(state)


class FrontTracker(Tracker):
    """Records the front position at every step: :attr:`data` is a DataFrame."""

    def __init__(self, interval: float | None = None):
        super().__init__(interval)
        self.t: list[float] = []
        self.x: list[float] = []

    def initialize(self, state):
        self.handle(state)

    def handle(self, state):
        self.t.append(state.t)
        self.x.append(state.front)
        return None

    @property
    def data(self) -> pd.DataFrame:
        return pd.DataFrame({"t_s": self.t, "x_front_m": self.x})


class ProfileTracker(Tracker):
    """Keeps snapshots of the gap and pressure profiles every ``interval`` seconds; a 2D
    problem (one with a ``field`` method) also gives its whole (x, y) fields."""

    def __init__(self, interval: float):
        super().__init__(interval)
        self.frames: list[pd.DataFrame] = []
        self.field_frames: list[pd.DataFrame] = []

    def initialize(self, state):
        self.handle(state)
        self._next = state.t + self.interval

    def handle(self, state):
        x, gap, pressure = state.problem.profile(state.y)
        self.frames.append(pd.DataFrame({"t_s": state.t, "x_m": x, "gap_m": gap,
                                         "pressure_Pa": pressure}))
        if hasattr(state.problem, "field"):
            x, y, gap, pressure = state.problem.field(state.y)
            self.field_frames.append(pd.DataFrame({
                "t_s": state.t, "y_m": np.repeat(y, x.size), "x_m": np.tile(x, y.size),
                "gap_m": gap.ravel(), "pressure_Pa": pressure.ravel()}))
        return None

    def finalize(self, state):
        if not self.frames or self.frames[-1]["t_s"].iloc[0] < state.t:
            self.handle(state)

    @property
    def data(self) -> pd.DataFrame:
        return pd.concat(self.frames, ignore_index=True) if self.frames else pd.DataFrame()

    @property
    def fields(self) -> pd.DataFrame:
        """2D: long table ``t_s``, ``y_m``, ``x_m``, ``gap_m``, ``pressure_Pa`` (else empty)."""
        return (pd.concat(self.field_frames, ignore_index=True) if self.field_frames
                else pd.DataFrame())


class ProgressTracker(Tracker):
    """A rich progress bar on a terminal (silent when stderr is not a TTY or quiet).

    It shows the simulated time against ``t_end``, the front position and the wall time
    spent (``--json`` runs it quiet: bondlab/cli.py passes ``progress=False``).
    """

    def __init__(self, t_end: float, enabled: bool | None = None, interval: float = 0.02):
        super().__init__(interval)
        self.t_end = t_end
        self.enabled = sys.stderr.isatty() if enabled is None else enabled
        self._progress = None

    def initialize(self, state):
        if not self.enabled:
            return
        from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

        self._progress = Progress(TextColumn("{task.description}"), BarColumn(),
                                  TextColumn("wall"), TimeElapsedColumn(), transient=True)
        self._progress.start()
        self._task = self._progress.add_task("simulating", total=self.t_end)

    def handle(self, state):
        if self._progress is not None:
            self._progress.update(self._task, completed=state.t,
                                  description=self.describe(state))
        return None

    def describe(self, state) -> str:
        """The line shown: simulated time of ``t_end`` and the front position."""
        return (f"t {state.t:8.4f} / {self.t_end:g} s · front {state.front * 1e3:7.2f} mm")

    def finalize(self, state):
        if self._progress is not None:
            self._progress.stop()
            self._progress = None


class StopTracker(Tracker):
    """Stops the run when the front reaches the far edge or has stopped.

    Parameters
    ----------
    length : float
        Far edge, m.
    margin : float
        The front "reached the end" within this distance of it, m.
    v_scale : float
        Expected front velocity, m/s: the front "stopped" when it moved less than
        ``stop_fraction · v_scale · window`` during the last ``window`` seconds.
    window : float
        Observation window for the stop test, s.
    """

    def __init__(self, length: float, margin: float, v_scale: float, window: float = 0.5,
                 stop_fraction: float = 0.01, interval: float | None = None):
        super().__init__(interval)
        self.length, self.margin = length, margin
        self.v_scale, self.window, self.stop_fraction = v_scale, window, stop_fraction
        self._t: list[float] = []
        self._x: list[float] = []

    def handle(self, state):
        x = state.front
        self._t.append(state.t)
        self._x.append(x)
        if x >= self.length - self.margin:
            return Stop("reached_end")
        t_now = state.t
        if t_now > 2.0 * self.window:
            x_then = float(np.interp(t_now - self.window, self._t, self._x))
            if x - x_then < self.stop_fraction * self.v_scale * self.window:  # or receding
                return Stop("stopped")
        return None


class RegridTracker(Tracker):
    """Asks for a new fine zone (moved with the front, or extended) when the policy says
    the front nears the end of the present one.

    Parameters
    ----------
    policy : FineZonePolicy
    interval : float, optional
    """

    def __init__(self, policy: FineZonePolicy, interval: float | None = None):
        super().__init__(interval)
        self.policy = policy

    def handle(self, state):
        if self.policy.due(state.problem.grid, state.front):
            return Regrid(state.front)
        return None


class LinesTracker(Tracker):
    """Records the front on every row of a 2D problem (centre, edge, strips).

    The rows of each step are kept beside its fronts (:attr:`ys`): a moving fine zone over
    a pattern rebuilds them (:mod:`bondlab.sim.pattern_grid`). :attr:`nodes_max` is the
    largest problem seen.
    """

    def __init__(self, interval: float | None = None):
        super().__init__(interval)
        self.t: list[float] = []
        self.rows: list[np.ndarray] = []
        self.ys: list[np.ndarray] = []
        self.nodes_max = 0

    def initialize(self, state):
        self.handle(state)

    def handle(self, state):
        self.t.append(state.t)
        self.rows.append(state.problem.row_fronts(state.gap))
        # the rows of the fronts (a two-plate problem's y holds both plates' rows)
        self.ys.append(np.asarray(getattr(state.problem, "row_y", state.problem.y)))
        self.nodes_max = max(self.nodes_max, int(state.problem.n))
        return None
