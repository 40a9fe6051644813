"""Timestamp files of the lab camera: parsing, pairing with frames, drop detection.

The camera writes ``<name>.txt`` next to the frames, one line per *recorded* frame
(docs/design.md, "Sequence folder"). Accepted line layouts::

    index seconds               1  0.000
    filename seconds            img000001.tif  0.000
    seconds                     0.000
    index HH:MM:SS.ffffff       1  13:02:11.250000   (``filename HH:MM:SS`` too)

Separators: tab, semicolon, whitespace or comma. Decimal point or decimal comma.
``#`` starts a comment; one header line (text before the first data line) is skipped.

Rules (documented, tested):

* The field separator of a line is a tab or semicolon if the line has one; else a comma
  if commas separate fields in this file; else whitespace. Commas separate fields when
  some line (without tab/semicolon, whose comma-split fields hold no whitespace) has
  more than one comma, a comma followed by a space, a filename first field, or a second
  field containing ``.`` or ``:``. Otherwise a comma is a decimal comma (``0,083`` →
  0.083 s, ``1 0,083`` → frame 1 at 0.083 s).
* Every data line of a file must have the same layout; the first data line decides.
* Clock times that decrease by more than 12 h are taken as a midnight crossing and get
  +24 h (reported in :attr:`TimestampReport.midnight_wraps`).
* Pairing with image files is by frame number. A file without a line and a line without a
  file are both excluded (never invented) and reported. A duplicated number keeps its first
  line. If the indices contain 0 and no file is numbered 0, the indices are 0-based and
  are shifted by +1 (reported). A ``seconds``-only file has no numbers: it pairs with the
  files in order and must then have exactly one line per file.
* Times must increase with the frame number: a kept frame whose time is not later than
  the previous kept frame's (times that go backwards, or equal times) is refused with
  one :class:`~bondlab.errors.InputError` naming the file, the line and the frame. Such
  a file cannot say which of the two times is wrong, and excluding one frame would keep
  the other's wrong time; nothing is corrected. (Clock times that decrease by more than
  12 h are a midnight crossing, above, not a backwards time.)
* Frame numbers above :data:`MAX_FRAME_NUMBER` make a line unreadable.
* Any other line that cannot be read raises :class:`~bondlab.errors.InputError`
  naming the file and the line.
"""

from __future__ import annotations

import math
import re
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from bondlab.errors import InputError

__all__ = [
    "LAYOUTS",
    "MAX_FRAME_NUMBER",
    "TimestampReport",
    "TimestampTable",
    "detect_long_intervals",
    "format_timestamps",
    "missing_numbers",
    "pair_by_number",
    "pair_in_order",
    "parse_timestamps",
    "read_timestamps",
]

#: Line layouts this module reads and writes.
LAYOUTS = (
    "index seconds",
    "filename seconds",
    "seconds",
    "index clock",
    "filename clock",
)

_EXPECTED_LINE = (
    "a timestamp line 'index seconds', 'filename seconds', 'seconds' or "
    "'index HH:MM:SS.ffffff' (tab, space, comma or semicolon separated)"
)
_NUMBER = re.compile(r"^[+-]?(?:\d+(?:[.,]\d*)?|[.,]\d+)(?:[eE][+-]?\d+)?$")
_INDEX = re.compile(r"^\d+$")
_CLOCK = re.compile(r"^(\d{1,2}):(\d{2}):(\d{2}(?:[.,]\d+)?)$")
_FILENAME = re.compile(r"^(.*?)(\d+)\.(tif|tiff|png|bmp|jpg|jpeg)$", re.IGNORECASE)
_LETTER = re.compile(r"[A-Za-z]")
_DAY_S = 86400.0
#: Largest frame number accepted (7 digits; the camera writes 6).
MAX_FRAME_NUMBER = 9_999_999
_LONG_INTERVAL_FACTOR = 1.5  # "intervals > 1.5 × median" (issue, docs/design.md)


@dataclass(frozen=True)
class TimestampTable:
    """The lines of one timestamp file, as written (no pairing yet).

    Attributes
    ----------
    source : str
        File the lines came from.
    frame_numbers : ndarray of int64
        Frame number of every data line (the line's ordinal, 1-based, for ``seconds``).
    times_s : ndarray of float64
        Time of every data line in seconds (clock times: seconds after the first line's
        midnight, midnight crossings corrected).
    line_numbers : ndarray of int64
        1-based line number of every data line in the file.
    layout : str
        One of :data:`LAYOUTS`.
    header : str or None
        The header line, if one was skipped.
    midnight_wraps : tuple of int
        Line numbers where a clock time crossed midnight (+24 h applied).
    """

    source: str
    frame_numbers: np.ndarray
    times_s: np.ndarray
    line_numbers: np.ndarray
    layout: str
    header: str | None = None
    midnight_wraps: tuple[int, ...] = ()

    @property
    def numbered(self) -> bool:
        """True when the lines carry frame numbers (index or filename layouts)."""
        return self.layout != "seconds"

    def __len__(self) -> int:
        return int(self.frame_numbers.size)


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


# -- parsing --------------------------------------------------------------------------


def _to_float(text: str) -> float | None:
    if not _NUMBER.match(text):
        return None
    value = float(text.replace(",", "."))
    return value if math.isfinite(value) else None


def _clock_to_s(text: str) -> float | None:
    match = _CLOCK.match(text)
    if not match:
        return None
    hours, minutes = int(match.group(1)), int(match.group(2))
    seconds = float(match.group(3).replace(",", "."))
    if hours > 23 or minutes > 59 or seconds >= 60.0:
        return None
    return hours * 3600.0 + minutes * 60.0 + seconds


def _split(line: str, comma_separates: bool) -> list[str]:
    for sep in ("\t", ";"):
        if sep in line:
            return [part.strip() for part in line.split(sep)]
    if comma_separates and "," in line:
        return [part.strip() for part in line.split(",")]
    return line.split()


def _comma_separates(data_lines: list[str]) -> bool:
    """Decide, once per file, whether a comma (in lines without tab/semicolon) separates."""
    for line in data_lines:
        if "\t" in line or ";" in line or "," not in line:
            continue
        parts = [part.strip() for part in line.split(",")]
        if _LETTER.search(line) and not _FILENAME.match(parts[0]):
            continue  # a header line says nothing about the data's separator
        if any(len(part.split()) > 1 for part in parts):
            continue  # "1 0,083": whitespace-separated with a decimal comma
        if len(parts) != 2 or re.search(r",\s", line):
            return True
        first, second = parts
        if _FILENAME.match(first) or "." in second or ":" in second:
            return True
    return False


def _read_line(parts: list[str]) -> tuple[str, int | None, float] | None:
    """Return (layout, frame number or None, time in s) or None if unreadable."""
    if len(parts) == 1:
        seconds = _to_float(parts[0])
        return None if seconds is None else ("seconds", None, seconds)
    if len(parts) != 2 or not parts[0] or not parts[1]:
        return None
    key, value = parts
    if _INDEX.match(key):
        kind, number = "index", int(key)
    else:
        match = _FILENAME.match(key)
        if not match:
            return None
        kind, number = "filename", int(match.group(2))
    if number > MAX_FRAME_NUMBER:
        return None
    seconds = _to_float(value)
    if seconds is not None:
        return (f"{kind} seconds", number, seconds)
    clock = _clock_to_s(value)
    if clock is not None:
        return (f"{kind} clock", number, clock)
    return None


def parse_timestamps(text: str, source: str = "<timestamps>") -> TimestampTable:
    """Parse the text of a timestamp file.

    Parameters
    ----------
    text : str
        Whole file content.
    source : str, optional
        Name used in error messages (the file path).

    Returns
    -------
    TimestampTable
        The data lines, in file order, with midnight crossings corrected.

    Raises
    ------
    InputError
        A line that is neither a comment, the header nor a data line of the file's layout;
        or a file without any data line.

    Examples
    --------
    >>> table = parse_timestamps("# frame time\\n1\\t0,000\\n2\\t0,083\\n")
    >>> table.layout, table.frame_numbers.tolist(), table.times_s.tolist()
    ('index seconds', [1, 2], [0.0, 0.083])
    """
    stripped: list[tuple[int, str]] = []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip().lstrip("\ufeff")
        if line:
            stripped.append((lineno, line))
    comma_separates = _comma_separates([line for _, line in stripped])

    header: str | None = None
    layout: str | None = None
    numbers: list[int] = []
    times: list[float] = []
    linenos: list[int] = []
    for lineno, line in stripped:
        parsed = _read_line(_split(line, comma_separates))
        if parsed is None:
            if layout is None and header is None and _LETTER.search(line):
                header = line
                continue
            raise InputError(source, f"line {lineno}", _EXPECTED_LINE, got=line)
        line_layout, number, seconds = parsed
        if layout is None:
            layout = line_layout
        elif line_layout != layout:
            raise InputError(
                source, f"line {lineno}", f"the same layout as the first data line ({layout})",
                got=line,
            )
        numbers.append(len(numbers) + 1 if number is None else number)
        times.append(seconds)
        linenos.append(lineno)
    if layout is None:
        raise InputError(source, "lines", "at least one timestamp line", got="no data line")

    wraps: list[int] = []
    if layout.endswith("clock"):
        offset = 0.0
        previous = times[0]
        for k in range(1, len(times)):
            raw_time = times[k]
            if raw_time + offset < previous - _DAY_S / 2:  # crossed midnight
                offset += _DAY_S
                wraps.append(linenos[k])
            times[k] = raw_time + offset
            previous = times[k]
    return TimestampTable(
        source=str(source),
        frame_numbers=np.asarray(numbers, dtype=np.int64),
        times_s=np.asarray(times, dtype=np.float64),
        line_numbers=np.asarray(linenos, dtype=np.int64),
        layout=layout,
        header=header,
        midnight_wraps=tuple(wraps),
    )


def read_timestamps(path: str | Path) -> TimestampTable:
    """Read and parse a timestamp file (opened read-only).

    Parameters
    ----------
    path : str or Path
        The ``<name>.txt`` file.

    Returns
    -------
    TimestampTable

    Raises
    ------
    InputError
        Missing or undecodable file, or an unreadable line (see :func:`parse_timestamps`).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "a.txt"
    >>> _ = p.write_text("1 0.0\\n2 0.1\\n")
    >>> len(read_timestamps(p))
    2
    """
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise InputError(str(path), "file", "a readable timestamp file", got=exc.strerror) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
    if "\x00" in text:
        raise InputError(str(path), "file", "a text timestamp file", got="binary data")
    return parse_timestamps(text, source=str(path))


def format_timestamps(
    frame_numbers,
    times_s,
    *,
    layout: str = "index seconds",
    separator: str = "\t",
    decimal_comma: bool = False,
    name: str = "frame",
    ext: str = "tif",
    header: str | None = "frame\ttime_s",
    digits: int = 6,
    clock_start_s: float = 0.0,
) -> str:
    """Write timestamp lines in any layout :func:`parse_timestamps` reads.

    Parameters
    ----------
    frame_numbers, times_s : array_like
        One entry per recorded frame.
    layout : str, optional
        One of :data:`LAYOUTS`.
    separator : str, optional
        Tab, space, comma or semicolon.
    decimal_comma : bool, optional
        Write ``0,083`` instead of ``0.083`` (not with a comma separator).
    name, ext : str, optional
        Frame file prefix and extension for the ``filename`` layouts.
    header : str or None, optional
        Header line written as a ``#`` comment.
    digits : int, optional
        Decimals of the seconds.
    clock_start_s : float, optional
        Clock time of ``t = 0`` in seconds after midnight (clock layouts; wraps at 24 h).

    Returns
    -------
    str
        The file content.

    Examples
    --------
    >>> format_timestamps([1, 2], [0.0, 0.5], header=None)
    '1\\t0.000000\\n2\\t0.500000\\n'
    """
    if layout not in LAYOUTS:
        raise InputError("format_timestamps", "layout", f"one of {LAYOUTS}", got=layout)
    if decimal_comma and separator == ",":
        raise InputError("format_timestamps", "decimal_comma", "a separator other than ','")
    lines = [] if header is None else [f"# {header}"]
    pairs = zip(np.asarray(frame_numbers).tolist(), np.asarray(times_s).tolist(), strict=True)
    for number, t_s in pairs:
        if layout.endswith("clock"):
            scale = 10**digits
            ticks = round((clock_start_s + t_s) * scale) % (86400 * scale)
            hours, rest = divmod(ticks, 3600 * scale)
            minutes, rest = divmod(rest, 60 * scale)
            seconds, fraction = divmod(rest, scale)
            value = f"{hours:02d}:{minutes:02d}:{seconds:02d}"
            if digits > 0:
                value += f".{fraction:0{digits}d}"
        else:
            value = f"{t_s:.{digits}f}"
        if decimal_comma:
            value = value.replace(".", ",")
        if layout == "seconds":
            lines.append(value)
            continue
        key = f"{name}{int(number):06d}.{ext}" if layout.startswith("filename") else str(number)
        lines.append(f"{key}{separator}{value}")
    return "\n".join(lines) + "\n"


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
            raise InputError(source, "fps", "a timestamp file or a positive --fps", got=fps)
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
