"""Timestamp file dialects: the line layouts of the lab camera's ``<name>.txt``, read and
written (the rules are in :mod:`bondlab.io.timestamps`; pairing the lines with frames is
:mod:`bondlab.io.pairing`).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bondlab.errors import InputError

__all__ = ["LAYOUTS", "MAX_FRAME_NUMBER", "TimestampTable", "format_timestamps",
           "parse_timestamps", "read_timestamps"]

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

