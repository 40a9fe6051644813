"""Live tracking while the camera records (``bondlab track SEQ_DIR --watch``).

:func:`follow` takes the frames of a folder as they are completed
(:class:`bondlab.io.watch.FolderWatch`), locates the front on each one with the per-frame
locator of the offline tracker (:func:`bondlab.vision.front.line_profile`,
:func:`bondlab.vision.front.front_position` and its temporal prior), keeps a live fronts
table, and every ``every`` frames re-fits the velocity
(:func:`bondlab.vision.track.front_velocity`, the offline fit) and refreshes
``fronts.csv``/``fronts.parquet`` and ``chronograph.png`` in ``--out`` (atomic writes,
:func:`bondlab._files.atomic_write`) — less often when a refresh would take more than a
fifth of the wall time. A terminal line shows frame, time, front position,
current velocity ± u and status.

It stops when nothing arrived for ``idle_s`` seconds, or on Ctrl-C. The results of the
command are then those of an offline ``bondlab track`` of the completed folder: the CLI
runs the offline pipeline on it (the live pass cannot be identical: the offline tracker
places its lines and bonded level using the *last* frame, which does not exist yet while
recording). Live, the measuring lines are the flat-beam lines of the first frame.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

import numpy as np
import pandas as pd

from bondlab.errors import BondlabError
from bondlab.io.sequence import Sequence
from bondlab.io.timestamps import detect_long_intervals
from bondlab.io.watch import ArrivedFrame, FolderWatch, WatchEvent
from bondlab.vision.front import front_position, line_profile
from bondlab.vision.track import (
    FrontTrack,
    _consensus_fix,
    _LineFollower,
    _scale,
    beam_edges,
    front_velocity,
    measuring_lines,
)

__all__ = ["LiveRun", "LiveTracker", "follow"]

_COLUMNS = ["frame", "t_s", "line", "y_m", "x_m", "quality"]


class LiveTracker:
    """Front positions of frames given one at a time (the live half of ``--watch``).

    Parameters
    ----------
    calibration : Calibration or float
        Pixel scale (a float: pixels per mm).
    roi, direction
        As for :func:`bondlab.io.open_sequence`.
    lines, width_px, sigma_px, method, min_snr, rel_strength, min_contrast
        As for :func:`bondlab.vision.track.track_fronts`.
    window : "auto", "thesis" or (t0, t1)
        Steady window of the live velocity fit.

    Examples
    --------
    >>> from bondlab.synth import WaveSpec, render_sequence
    >>> from bondlab.io import open_sequence
    >>> import tempfile
    >>> d = tempfile.mkdtemp()
    >>> _ = render_sequence(WaveSpec(shape=(64, 200), n_frames=12, supersample=1,
    ...                              velocity_m_s=0.01), d)
    >>> seq = open_sequence(d)
    >>> live = LiveTracker(10.0)
    >>> for n, t, frame in zip(seq.frame_numbers, seq.times_s, seq):
    ...     _ = live.add(n, t, frame)
    >>> res = live.velocity()
    >>> res.status, round(res.velocity_m_s * 1e3, 1)
    ('steady', 10.0)
    """

    def __init__(self, calibration, *, roi=None, direction: str = "+x", lines: int = 3,
                 width_px: int | None = None, sigma_px: float = 2.0, method: str = "peak",
                 min_snr: float = 6.0, rel_strength: float = 0.4, min_contrast: float = 0.1,
                 window="auto"):
        self._calibration = calibration
        self._roi, self._direction = roi, direction
        self._n_lines, self._width_px = lines, width_px
        self._sigma_px = sigma_px
        self._locate: dict[str, Any] = {"sigma_px": sigma_px, "method": method, "min_snr": min_snr,
                        "rel_strength": rel_strength, "min_contrast": min_contrast}
        self.window = window
        self._rows: list[tuple] = []
        self._numbers: list[int] = []
        self._times: list[float] = []
        self._t0: float | None = None
        self._seq: Sequence | None = None
        self.geometry: pd.DataFrame | None = None
        self.reference_frame: np.ndarray | None = None
        self.dropped_frames: list[int] = []

    def _start(self, image: np.ndarray) -> Sequence:
        seq = self._seq = Sequence.from_frames([image], [0.0], roi=self._roi,
                                               direction=self._direction,
                                               px_per_mm=self._calibration)
        px_x, px_y, u_rel, _ = _scale(seq, None)
        self.px_per_m, self.scale_u_rel = (px_x, px_y), u_rel
        first = seq[0]
        self.reference_frame = first
        edges = beam_edges(first)
        self.geometry = measuring_lines([edges], self._n_lines, self._width_px)
        self.geometry["y_m"] = self.geometry["row"] / px_y
        self._followers = [_LineFollower(first.shape[1], self._sigma_px)
                           for _ in range(len(self.geometry))]
        self._line_rows = list(self.geometry.itertuples(index=False))
        self._rows_px = self.geometry["row"].to_numpy(float)
        return seq

    def add(self, number: int, time_s: float, image: np.ndarray) -> list[float]:
        """Locate the front on one raw frame; returns its x (m, NaN: none) per line."""
        seq = self._seq
        if seq is None:
            seq = self._start(image)
            self._t0 = float(time_s)
        frame = seq.orient(np.asarray(image))
        t = float(time_s) - cast(float, self._t0)  # set with the sequence, by the first frame
        px_x = self.px_per_m[0]
        xs, points, profiles = [], [], []
        for line, follower in zip(self._line_rows, self._followers, strict=True):
            window, expect, tol = follower.window(t)
            profile = line_profile(frame, line.row, line.width_px)
            point = None
            if not follower.exited:
                point = front_position(profile, search_px=window, expect_px=expect,
                                       expect_tol_px=tol, **self._locate)
            points.append(point)
            profiles.append((profile, window))
        # a line held back by a bubble on the front: searched again where the others see it
        _consensus_fix(points, profiles, self._rows_px, self._followers, self._locate)
        for line, follower, point in zip(self._line_rows, self._followers, points,
                                         strict=True):
            if point is not None and point.found:
                follower.add(t, point.x_px)
                xs.append(point.x_px / px_x)
                self._rows.append((int(number), t, int(line.line), float(line.y_m),
                                   point.x_px / px_x, point.quality))
            else:
                xs.append(float("nan"))
                self._rows.append((int(number), t, int(line.line), float(line.y_m),
                                   float("nan"), 0.0))
        self._numbers.append(int(number))
        self._times.append(t)
        return xs

    def __len__(self) -> int:
        return len(self._numbers)

    @property
    def times_s(self) -> list[float]:
        """Times of the frames so far, from the first one (s)."""
        return self._times

    @property
    def fronts(self) -> pd.DataFrame:
        """The live fronts table (the columns of the offline one)."""
        return pd.DataFrame(self._rows, columns=_COLUMNS)

    def track(self) -> FrontTrack:
        """The frames so far as a :class:`~bondlab.vision.track.FrontTrack`."""
        numbers = np.asarray(self._numbers, dtype=np.int64)
        times = np.asarray(self._times, dtype=np.float64)
        reference = cast(np.ndarray, self.reference_frame)  # set by the first frame
        cols = reference.shape[1]
        return FrontTrack(
            fronts=self.fronts, lines=self.geometry, contours=None, frame_numbers=numbers,
            times_s=times, dropped_frames=list(self.dropped_frames),
            frame_interval_s=detect_long_intervals(numbers, times)[1],
            field_m=(0.0, (cols - 1) / self.px_per_m[0]), px_per_m=self.px_per_m,
            scale_u_rel=self.scale_u_rel, reference_frame=reference,
            metadata={"live": True},
        )

    def velocity(self):
        """Velocity of the frames so far (the offline fit), or None when not measurable."""
        if len(self) < 3:
            return None
        try:
            with np.errstate(all="ignore"):
                return front_velocity(self.track(), window=self.window)
        except (BondlabError, ArithmeticError, ValueError):
            return None  # too few points for the fit yet


@dataclass
class LiveRun:
    """What the live pass saw (the results themselves come from the offline pass).

    Attributes
    ----------
    frames : int
        Frames tracked live.
    stopped_by : str
        ``"idle"`` or ``"interrupt"`` (Ctrl-C).
    events : list of WatchEvent
        Dropped frames, missing timestamp lines, late frames, other names.
    last_line : str
        The last terminal line shown.
    refreshed : int
        Times the ``--out`` files were refreshed.
    """

    frames: int = 0
    stopped_by: str = "idle"
    events: list[WatchEvent] = field(default_factory=list)
    last_line: str = ""
    refreshed: int = 0


def status_line(arrived: ArrivedFrame, t_s: float, xs: list[float], result) -> str:
    """The live terminal line: frame, t, front position, velocity ± u, status."""
    seen = [x for x in xs if np.isfinite(x)]
    x_text = f"x {np.mean(seen) * 1e3:7.2f} mm" if seen else "x      —   "
    if result is not None and result.velocity_m_s is not None:
        v_text = (f"v {result.velocity_m_s * 1e3:.3f} ± "
                  f"{(result.velocity_u_m_s or 0.0) * 1e3:.3f} mm/s")
    else:
        v_text = "v —"
    status = result.status if result is not None else "tracking"
    return (f"frame {arrived.number:>7d}  t {t_s:9.4f} s  {x_text}  {v_text}  {status}")


def _refresh(tracker: LiveTracker, out_dir: Path) -> None:
    from bondlab._files import write_table
    from bondlab.vision.chronograph import plot_chronograph

    write_table(tracker.fronts, out_dir, "fronts")
    plot_chronograph(tracker.track(), out_dir / "chronograph.png")


def follow(folder, tracker: LiveTracker, *, fps: float | None = None,
           out_dir: Path | None = None, idle_s: float = 5.0, every: int = 25,
           poll_s: float = 0.02, show: Callable[[str], None] | None = None,
           on_frame: Callable[[ArrivedFrame], None] | None = None) -> LiveRun:
    """Track a folder live until it is idle for ``idle_s`` s or Ctrl-C.

    Parameters
    ----------
    folder : str or Path
        The folder the camera writes.
    tracker : LiveTracker
    fps : float, optional
        Frame rate when there is no timestamp file.
    out_dir : Path, optional
        Refresh ``fronts.csv``, ``fronts.parquet`` and ``chronograph.png`` here.
    idle_s : float, optional
        Stop when nothing arrived for this long.
    every : int, optional
        Refit the velocity and refresh the files every ``every`` frames; less often when
        a refresh takes more than a fifth of the time since the previous one (the refit
        and the figure grow with the recording: the live pass must not fall behind
        because of them).
    poll_s : float, optional
        Interval between two looks at the folder.
    show : callable, optional
        Receives the terminal line (at most 20 times a second, and the last one).
    on_frame : callable, optional
        Called with every frame taken (tests).

    Returns
    -------
    LiveRun

    Raises
    ------
    RecordingRestarted
        The numbering restarted in the folder (see :mod:`bondlab.io.watch`).
    """
    if int(every) < 1:
        from bondlab._validate import ARGUMENT
        from bondlab.errors import InputError

        raise InputError(ARGUMENT, "every", "an integer >= 1", got=every)
    watch = FolderWatch(folder, fps=fps, idle_s=idle_s, poll_s=poll_s)
    run = LiveRun(events=watch.events)
    result = None
    shown_at = -1.0
    line = ""
    last = None
    refreshed_at, refresh_cost = -math.inf, 0.0
    try:
        for arrived in watch.frames():
            if on_frame is not None:
                on_frame(arrived)
            xs = tracker.add(arrived.number, arrived.time_s, arrived.image)
            tracker.dropped_frames = [n for e in watch.events if e.kind == "dropped"
                                      for n in e.frames]
            run.frames += 1
            now = time.monotonic()
            if run.frames % int(every) == 0 and now - refreshed_at >= 4.0 * refresh_cost:
                result = tracker.velocity()
                if out_dir is not None:
                    _refresh(tracker, out_dir)
                    run.refreshed += 1
                refreshed_at = time.monotonic()
                refresh_cost = refreshed_at - now
            last = (arrived, xs)
            line = status_line(arrived, tracker.times_s[-1], xs, result)
            now = time.monotonic()
            if show is not None and now - shown_at >= 0.05:
                show(line)
                shown_at = now
    except KeyboardInterrupt:
        run.stopped_by = "interrupt"
    if last is not None:  # the last line with the velocity of every frame
        run.last_line = status_line(last[0], tracker.times_s[-1], last[1],
                                    tracker.velocity())
        if show is not None:
            show(run.last_line)
    return run


def terminal_line(text: str) -> None:
    """Write ``text`` over the current terminal line (stderr)."""
    sys.stderr.write("\r" + text.ljust(100)[:120])
    sys.stderr.flush()
