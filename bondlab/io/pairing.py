"""Pairing timestamp lines with frames, and drop detection: by frame number (a folder of
numbered frames) or in order (a stack or a video); the rules are in
:mod:`bondlab.io.timestamps`.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from bondlab.errors import InputError
from bondlab.io.dialects import TimestampTable

__all__ = ["TimestampReport", "detect_long_intervals", "missing_numbers", "pair_by_number",
           "pair_in_order"]

_LONG_INTERVAL_FACTOR = 1.5  # "intervals > 1.5 × median" (issue, docs/design.md)


@dataclass
class TimestampReport:
    """What pairing frames with timestamps found, and what it corrected.

    Attributes
    ----------
    source : str
        Timestamp file (or ``"fps=<value>"`` when times come from a fixed rate).
    layout : str
        Line layout of the file (``"fps"`` without a file).
    n_lines, n_files, n_frames : int
        Data lines read, image files/pages found, frames kept (paired).
    dropped_frames : list of int
        Frame numbers missing from both files and lines between the first and last frame:
        frames the camera dropped.
    missing_lines : list of int
        Frames with an image but no timestamp line (excluded, never given a made-up time).
    missing_files : list of int
        Timestamp lines without an image (excluded).
    duplicates : list of int
        Frame numbers with more than one line (the first line is kept).
    backwards : list of int
        Kept frames whose time is not later than the previous kept frame's. Always empty
        from :func:`pair_by_number` and :func:`pair_in_order`, which refuse such files
        (kept in the report's fields for the ``info`` JSON contract).
    long_intervals : list of int
        Kept frames preceded by an interval > 1.5 × the median frame interval although the
        numbers are consecutive: a drop the numbering does not show.
    midnight_wraps : list of int
        Line numbers where a clock time crossed midnight (corrected by +24 h).
    index_offset : int
        Added to the file's indices to match the images (1 for 0-based indices).
    corrections : list of str
        One sentence per correction applied.
    """

    source: str
    layout: str
    n_lines: int
    n_files: int
    n_frames: int
    dropped_frames: list[int] = field(default_factory=list)
    missing_lines: list[int] = field(default_factory=list)
    missing_files: list[int] = field(default_factory=list)
    duplicates: list[int] = field(default_factory=list)
    backwards: list[int] = field(default_factory=list)
    long_intervals: list[int] = field(default_factory=list)
    midnight_wraps: list[int] = field(default_factory=list)
    index_offset: int = 0
    corrections: list[str] = field(default_factory=list)

    @property
    def clean(self) -> bool:
        """True when nothing was dropped, missing, duplicated or out of order."""
        return not (
            self.dropped_frames
            or self.missing_lines
            or self.missing_files
            or self.duplicates
            or self.backwards
            or self.long_intervals
        )

    def to_dict(self) -> dict:
        """Plain dict (JSON-ready) of every field."""
        return asdict(self)


# -- pairing and drop detection ---------------------------------------------------------


def missing_numbers(numbers) -> list[int]:
    """Frame numbers absent between the smallest and largest of ``numbers``.

    Examples
    --------
    >>> missing_numbers([1, 2, 5, 6, 8])
    [3, 4, 7]
    """
    present = np.unique(np.asarray(numbers, dtype=np.int64))
    if present.size == 0:
        return []
    full = np.arange(present[0], present[-1] + 1)
    return np.setdiff1d(full, present, assume_unique=True).tolist()


def detect_long_intervals(frame_numbers, times_s) -> tuple[list[int], float | None]:
    """Find intervals longer than 1.5 × the median frame interval at consecutive numbers.

    Parameters
    ----------
    frame_numbers, times_s : array_like
        Kept frames, in order.

    Returns
    -------
    long_intervals : list of int
        Frame numbers ending such an interval.
    median_interval_s : float or None
        Median interval between consecutively numbered frames (all frames if none are
        consecutive); None with fewer than two frames or no positive interval.

    Examples
    --------
    >>> detect_long_intervals([1, 2, 3, 4], [0.0, 0.5, 1.5, 2.0])
    ([3], 0.5)
    """
    numbers = np.asarray(frame_numbers, dtype=np.int64)
    times = np.asarray(times_s, dtype=np.float64)
    if numbers.size < 2:
        return [], None
    dn = np.diff(numbers)
    dt = np.diff(times)
    step = dn == 1
    sample = dt[step & (dt > 0)]
    if sample.size == 0:
        positive = (dt > 0) & (dn > 0)
        if not positive.any():
            return [], None
        sample = dt[positive] / dn[positive]
    median = float(np.median(sample))
    long = step & (dt > _LONG_INTERVAL_FACTOR * median)
    return numbers[1:][long].tolist(), median


def _refuse_backwards(table: TimestampTable, numbers: np.ndarray, times: np.ndarray,
                      rows: np.ndarray) -> None:
    """Refuse kept frames whose time is not later than the previous kept frame's.

    ``rows`` are the positions of the kept frames' lines in ``table``.
    """
    if numbers.size < 2:
        return
    bad = np.flatnonzero(np.diff(times) <= 0)
    if bad.size == 0:
        return
    k = int(bad[0]) + 1
    raise InputError(
        table.source, f"line {int(table.line_numbers[rows[k]])}",
        f"times increasing with the frame number (frame {int(numbers[k])} at "
        f"{times[k]:.6g} s is not later than frame {int(numbers[k - 1])} at "
        f"{times[k - 1]:.6g} s)", got=f"{bad.size} backwards or repeated time(s)")


def _finish(report: TimestampReport, numbers: np.ndarray, times: np.ndarray) -> float | None:
    """Fill dropped/backwards/long-interval fields; return the median interval."""
    report.n_frames = int(numbers.size)
    if numbers.size >= 2:
        back = np.diff(times) <= 0
        report.backwards = numbers[1:][back].tolist()
    report.long_intervals, median = detect_long_intervals(numbers, times)
    return median


def pair_by_number(
    file_numbers, table: TimestampTable
) -> tuple[np.ndarray, np.ndarray, np.ndarray, TimestampReport]:
    """Pair image files with timestamp lines by frame number.

    Parameters
    ----------
    file_numbers : array_like of int
        Numbers of the image files found (any order).
    table : TimestampTable
        Parsed timestamp file.

    Returns
    -------
    numbers : ndarray of int64
        Frame numbers kept (sorted), each with a file and a line.
    times_s : ndarray of float64
        Their times, as written (not yet relative to the first frame).
    file_index : ndarray of int64
        For each kept frame, its position in ``file_numbers``.
    report : TimestampReport

    Raises
    ------
    InputError
        A ``seconds``-only file whose line count differs from the file count, or no frame
        with both a file and a line.

    Examples
    --------
    >>> from bondlab.io.dialects import parse_timestamps
    >>> table = parse_timestamps("1 0.0\\n2 0.1\\n4 0.3\\n")
    >>> numbers, times, idx, report = pair_by_number([1, 2, 3, 4], table)
    >>> numbers.tolist(), report.missing_lines, report.dropped_frames
    ([1, 2, 4], [3], [])
    """
    files = np.asarray(file_numbers, dtype=np.int64)
    report = TimestampReport(
        source=table.source, layout=table.layout, n_lines=len(table), n_files=int(files.size),
        n_frames=0, midnight_wraps=list(table.midnight_wraps),
    )
    if table.midnight_wraps:
        report.corrections.append(
            f"clock crossed midnight at line(s) {list(table.midnight_wraps)}: +24 h applied"
        )
    if not table.numbered:
        return _pair_seconds_only(files, table, report)
    line_numbers = table.frame_numbers
    file_set = set(files.tolist())
    if line_numbers.size and line_numbers.min() == 0 and 0 not in file_set:
        report.index_offset = 1
        line_numbers = line_numbers + 1
        report.corrections.append("0-based timestamp indices shifted by +1 to match the files")
    first_line, duplicates = _first_lines(line_numbers)
    report.duplicates = sorted(duplicates)
    if duplicates:
        report.corrections.append(
            f"duplicated timestamp lines for frame(s) {report.duplicates}: first line kept"
        )
    line_set = set(first_line)
    report.missing_lines = sorted(file_set - line_set)
    report.missing_files = sorted(line_set - file_set)
    if report.missing_lines:
        report.corrections.append(
            f"frame(s) {report.missing_lines} have no timestamp line: excluded"
        )
    if report.missing_files:
        report.corrections.append(
            f"timestamp line(s) for frame(s) {report.missing_files} have no image: excluded"
        )
    report.dropped_frames = missing_numbers(sorted(file_set | line_set))
    kept = np.asarray(sorted(file_set & line_set), dtype=np.int64)
    if kept.size == 0:
        raise InputError(
            table.source, "frame numbers", "at least one frame number shared with the images",
            got="none in common",
        )
    position = {n: i for i, n in enumerate(files.tolist())}
    file_index = np.asarray([position[n] for n in kept.tolist()], dtype=np.int64)
    rows = np.asarray([first_line[n] for n in kept.tolist()], dtype=np.int64)
    times = table.times_s[rows]
    _refuse_backwards(table, kept, times, rows)
    _finish(report, kept, times)
    return kept, times, file_index, report


def _pair_seconds_only(files: np.ndarray, table: TimestampTable, report: TimestampReport):
    """:func:`pair_by_number` for a seconds-only file: one line per file, in file order."""
    order = np.argsort(files, kind="stable")
    if len(table) != files.size:
        raise InputError(
            table.source, "lines",
            f"{files.size} lines (one per image file) in a seconds-only timestamp file",
            got=len(table),
        )
    report.corrections.append("seconds-only timestamps paired with the files in order")
    numbers = files[order]
    times = table.times_s.copy()
    _refuse_backwards(table, numbers, times, np.arange(numbers.size))
    _finish(report, numbers, times)
    report.dropped_frames = missing_numbers(numbers)
    return numbers, times, order.astype(np.int64), report


def _first_lines(line_numbers: np.ndarray) -> tuple[dict[int, int], set[int]]:
    """Line index of each frame number's first line, and the numbers seen twice or more."""
    first_line: dict[int, int] = {}
    duplicates: set[int] = set()
    for k, number in enumerate(line_numbers.tolist()):
        if number in first_line:
            duplicates.add(number)
        else:
            first_line[number] = k
    return first_line, duplicates


def pair_in_order(
    n_frames: int, table: TimestampTable | None = None, *, fps: float | None = None,
    source: str = "<frames>",
) -> tuple[np.ndarray, np.ndarray, TimestampReport]:
    """Number and time the frames of a stack or video (recorded frames, in order).

    Parameters
    ----------
    n_frames : int
        Pages or video frames found.
    table : TimestampTable, optional
        Timestamp lines, one per recorded frame in order (its numbers, if any, become the
        frame numbers, so drops show).
    fps : float, optional
        Fixed frame rate, used when there is no table: frame k (1-based) at (k − 1)/fps.
    source : str, optional
        Name of the stack or video, for messages.

    Returns
    -------
    numbers : ndarray of int64
    times_s : ndarray of float64
    report : TimestampReport

    Raises
    ------
    InputError
        Neither a table nor a positive fps; or a line count that is not the frame count.

    Examples
    --------
    >>> numbers, times, report = pair_in_order(3, fps=10.0)
    >>> numbers.tolist(), times.tolist()
    ([1, 2, 3], [0.0, 0.1, 0.2])
    """
    if table is None:
        if fps is None or not (math.isfinite(fps) and fps > 0):
            raise InputError(source, "fps", "a timestamp file or a positive fps", got=fps)
        numbers = np.arange(1, n_frames + 1, dtype=np.int64)
        times = (numbers - 1) / float(fps)
        report = TimestampReport(
            source=f"fps={fps:g}", layout="fps", n_lines=0, n_files=n_frames, n_frames=n_frames
        )
        _finish(report, numbers, times)
        return numbers, times, report
    if len(table) != n_frames:
        raise InputError(
            table.source, "lines", f"{n_frames} lines (one per frame of {source})",
            got=len(table),
        )
    report = TimestampReport(
        source=table.source, layout=table.layout, n_lines=len(table), n_files=n_frames,
        n_frames=n_frames, midnight_wraps=list(table.midnight_wraps),
    )
    if table.midnight_wraps:
        report.corrections.append(
            f"clock crossed midnight at line(s) {list(table.midnight_wraps)}: +24 h applied"
        )
    numbers = table.frame_numbers.copy()
    if table.numbered:
        if np.any(np.diff(numbers) <= 0):
            bad = int(np.flatnonzero(np.diff(numbers) <= 0)[0]) + 1
            raise InputError(
                table.source, f"line {int(table.line_numbers[bad])}",
                "frame numbers increasing in file order (frames of a stack are in order)",
                got=int(numbers[bad]),
            )
        if numbers.min() == 0:
            report.index_offset = 1
            numbers = numbers + 1
            report.corrections.append("0-based timestamp indices shifted by +1")
        report.dropped_frames = missing_numbers(numbers)
    times = table.times_s.copy()
    _refuse_backwards(table, numbers, times, np.arange(numbers.size))
    _finish(report, numbers, times)
    return numbers, times, report
