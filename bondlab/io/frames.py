"""The :class:`Sequence` type: kept frame numbers, their times, the timestamp report, a
region of interest, the orientation of the front and the pixel scale, over a reader that
loads one frame at a time (open one with :func:`bondlab.io.open_sequence`).
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np

from bondlab._deprecated import renamed_argument
from bondlab._validate import ARGUMENT
from bondlab.errors import InputError
from bondlab.io.pairing import TimestampReport, detect_long_intervals, missing_numbers
from bondlab.io.readers import _ArrayReader

__all__ = ["DIRECTIONS", "Sequence"]

#: Directions the front may run in the raw image; frames are turned so it runs along +x.
DIRECTIONS = ("+x", "-x", "+y", "-y")



def _parse_roi(roi, shape: tuple[int, int], source: str) -> tuple[int, int, int, int] | None:
    if roi is None:
        return None
    try:
        x0, y0, x1, y1 = (int(v) for v in roi)
    except (TypeError, ValueError):
        raise InputError(source, "roi", "four integers (x0, y0, x1, y1)", got=roi) from None
    rows, cols = shape
    if not (0 <= x0 < x1 <= cols and 0 <= y0 < y1 <= rows):
        raise InputError(
            source, "roi", f"0 <= x0 < x1 <= {cols} and 0 <= y0 < y1 <= {rows}", got=roi
        )
    return x0, y0, x1, y1


def pixel_scale_argument(where: str, px_per_mm=None, mm_per_px=None, px_mm=None):
    """The ``px_per_mm`` a sequence keeps, from the scale keywords of ``where``.

    ``px_per_mm``: a number, an (x, y) pair or a :class:`~bondlab.io.calibration.
    Calibration`; ``mm_per_px``: a number or an (x, y) pair, inverted here; ``px_mm``: the
    deprecated name of ``px_per_mm``. At most one of them.
    """
    px_per_mm = renamed_argument(where, "px_mm", "px_per_mm", px_mm, px_per_mm, stacklevel=4)
    if mm_per_px is None:
        return px_per_mm
    if px_per_mm is not None:
        raise InputError(ARGUMENT, "mm_per_px", f"px_per_mm or mm_per_px ({where}), not both",
                         "both")
    values = _scale_pair(mm_per_px, ARGUMENT, "mm_per_px", "mm per pixel")
    return (1.0 / values[0], 1.0 / values[1])


def _scale_pair(value, source: str, field: str, unit: str) -> tuple[float, float]:
    values = (value, value) if np.ndim(value) == 0 else tuple(value)
    try:
        x, y = (float(v) for v in values)
    except (TypeError, ValueError):
        raise InputError(source, field, f"a positive number or an (x, y) pair, {unit}",
                         got=value) from None
    if not (math.isfinite(x) and math.isfinite(y) and x > 0 and y > 0):
        raise InputError(source, field, f"positive finite {unit}", got=value)
    return x, y


def _parse_px_per_mm(px_per_mm, source: str) -> tuple[float | None, float | None]:
    if px_per_mm is None:
        return None, None
    if hasattr(px_per_mm, "px_per_mm_x"):
        return _scale_pair((px_per_mm.px_per_mm_x, px_per_mm.px_per_mm_y), source,
                           "px_per_mm", "pixels per mm")
    return _scale_pair(px_per_mm, source, "px_per_mm", "pixels per mm")


class Sequence:
    """A lazily read IR image sequence with frame numbers and times.

    Build one with :func:`open_sequence`. Frames are read one at a time, cropped to the
    region of interest and turned so the front runs along +x.

    Attributes
    ----------
    frame_numbers : ndarray of int64
        Camera frame number of every kept frame (dropped numbers are absent).
    times_s : ndarray of float64
        Time of every kept frame in seconds from the first kept frame of the source.
    report : TimestampReport
        What pairing frames and timestamps found and corrected.
    source : str
        Folder, stack or video path.
    kind : str
        ``"folder"``, ``"stack"``, ``"video"`` or ``"frames"`` (:meth:`from_frames`).
    px_per_mm_x, px_per_mm_y : float or None
        Pixels per mm along the (oriented) x and y axes, when known (``px_mm_x`` and
        ``px_mm_y``: their deprecated names, for one release).
    calibration : Calibration or None
        The :class:`~bondlab.io.calibration.Calibration` given as ``px_per_mm``, kept for
        provenance.

    Examples
    --------
    >>> import tempfile, pathlib, tifffile, numpy as np
    >>> from bondlab.io import open_sequence
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> for n in (1, 2, 4):
    ...     tifffile.imwrite(d / f"ir{n:06d}.tif", np.full((4, 6), n, np.uint16))
    >>> _ = (d / "ir.txt").write_text("1 0.0\\n2 0.1\\n4 0.3\\n")
    >>> seq = open_sequence(d)
    >>> len(seq), seq.frame_numbers.tolist(), seq.dropped_frames
    (3, [1, 2, 4], [3])
    >>> int(seq[2][0, 0])
    4
    """

    def __init__(
        self,
        reader,
        frame_numbers: np.ndarray,
        times_s: np.ndarray,
        report: TimestampReport,
        *,
        positions: np.ndarray,
        raw_shape: tuple[int, int],
        dtype: np.dtype,
        source: str,
        kind: str,
        roi=None,
        direction: str = "+x",
        px_per_mm=None,
    ):
        if direction not in DIRECTIONS:
            raise InputError(source, "direction", f"one of {DIRECTIONS}", got=direction)
        self._reader = reader
        self.frame_numbers = np.asarray(frame_numbers, dtype=np.int64)
        self.times_s = np.asarray(times_s, dtype=np.float64)
        self.report = report
        self._positions = np.asarray(positions, dtype=np.int64)
        rows, cols = (int(v) for v in raw_shape)
        self.raw_shape = (rows, cols)
        self.dtype = np.dtype(dtype)
        self.source = str(source)
        self.kind = kind
        self.roi = _parse_roi(roi, self.raw_shape, self.source)
        self.direction = direction
        self.calibration = px_per_mm if hasattr(px_per_mm, "px_per_mm_x") else None
        self.px_per_mm_x, self.px_per_mm_y = _parse_px_per_mm(px_per_mm, self.source)
        if direction in ("+y", "-y") and self.px_per_mm_x is not None:
            self.px_per_mm_x, self.px_per_mm_y = self.px_per_mm_y, self.px_per_mm_x

    @property
    def px_mm_x(self) -> float | None:
        """Deprecated name of :attr:`px_per_mm_x`, for one release."""
        return self.px_per_mm_x

    @property
    def px_mm_y(self) -> float | None:
        """Deprecated name of :attr:`px_per_mm_y`, for one release."""
        return self.px_per_mm_y

    # -- geometry --
    @property
    def shape(self) -> tuple[int, int]:
        """(rows, cols) of the frames returned (after ROI and orientation)."""
        if self.roi is None:
            rows, cols = self.raw_shape
        else:
            x0, y0, x1, y1 = self.roi
            rows, cols = y1 - y0, x1 - x0
        return (cols, rows) if self.direction in ("+y", "-y") else (rows, cols)

    def orient(self, image: np.ndarray) -> np.ndarray:
        """Crop a raw frame to the ROI and turn it so the front runs along +x."""
        return self._orient(np.asarray(image))

    def _orient(self, image: np.ndarray) -> np.ndarray:
        if self.roi is not None:
            x0, y0, x1, y1 = self.roi
            image = image[y0:y1, x0:x1]
        if self.direction == "-x":
            return image[:, ::-1]
        if self.direction == "+y":
            return image.T
        if self.direction == "-y":
            return image[::-1].T
        return image

    @classmethod
    def from_frames(cls, frames, times_s, *, frame_numbers=None, source: str = "<frames>",
                    roi=None, direction: str = "+x", px_per_mm=None, mm_per_px=None,
                    px_mm=None) -> Sequence:
        """A sequence over frames already in hand, so that they can be tracked.

        Parameters
        ----------
        frames : sequence of 2D arrays
            Anything with ``len`` and integer indexing that gives 2D frames: a list of
            arrays, a 3D array (frames first), a ``pims`` sequence, an ``imageio`` v3
            reader wrapped in a list. Frames are read one at a time, on request.
        times_s : array_like of float
            Time of every frame in seconds (strictly increasing); kept relative to the
            first frame.
        frame_numbers : array_like of int, optional
            Camera frame numbers (strictly increasing; gaps are dropped frames); default
            1, 2, 3 ...
        source : str, optional
            Name used in messages and metadata.
        roi, direction, px_per_mm, mm_per_px, px_mm
            As for :func:`open_sequence`.

        Returns
        -------
        Sequence
            ``kind == "frames"``.

        Raises
        ------
        InputError
            No frames, a count of times or numbers that differs from the frames,
            non-finite or non-increasing times or numbers, a frame that is not 2D.

        Examples
        --------
        >>> frames = [np.full((4, 6), k, np.uint16) for k in range(5)]
        >>> seq = Sequence.from_frames(frames, [0.5, 0.6, 0.7, 0.8, 0.9], mm_per_px=0.1)
        >>> len(seq), seq.shape, round(seq.fps, 6), seq.times_s[1].round(6)
        (5, (4, 6), 10.0, np.float64(0.1))
        """
        px_per_mm = pixel_scale_argument("Sequence.from_frames", px_per_mm, mm_per_px, px_mm)
        reader = _ArrayReader(frames, str(source))
        n = len(reader)
        if n == 0:
            raise InputError(str(source), "frames", "at least one frame", got=0)
        times = np.asarray(times_s, dtype=np.float64).ravel()
        if times.size != n:
            raise InputError(str(source), "times_s", f"{n} times (one per frame)",
                             got=int(times.size))
        if not np.all(np.isfinite(times)) or np.any(np.diff(times) <= 0):
            raise InputError(str(source), "times_s", "finite times increasing with the frame")
        if frame_numbers is None:
            numbers = np.arange(1, n + 1, dtype=np.int64)
        else:
            numbers = np.asarray(frame_numbers).ravel()
            if numbers.size != n or not np.issubdtype(numbers.dtype, np.integer) or \
                    np.any(np.diff(numbers) <= 0):
                raise InputError(str(source), "frame_numbers",
                                 f"{n} increasing integers (one per frame)")
            numbers = numbers.astype(np.int64)
        report = TimestampReport(source=str(source), layout="given", n_lines=n, n_files=n,
                                 n_frames=n, dropped_frames=missing_numbers(numbers))
        report.long_intervals = detect_long_intervals(numbers, times)[0]
        first = reader.read(0)
        return cls(reader, numbers, times - times[0], report, positions=np.arange(n),
                   raw_shape=first.shape, dtype=first.dtype, source=str(source),
                   kind="frames", roi=roi, direction=direction, px_per_mm=px_per_mm)

    # -- frame access --
    def __len__(self) -> int:
        return int(self.frame_numbers.size)

    def _read(self, k: int) -> np.ndarray:
        position = int(self._positions[k])
        image = self._reader.read(position)
        if image.shape != self.raw_shape or image.dtype != self.dtype:
            raise InputError(
                self._reader.source_of(position), "image",
                f"{self.raw_shape} {self.dtype} like the first frame",
                got=f"{image.shape} {image.dtype}",
            )
        return self._orient(image)

    def __getitem__(self, key):
        """Frame at position ``key`` (int), or a sub-sequence (slice), read lazily."""
        if isinstance(key, slice):
            sub = object.__new__(Sequence)
            sub.__dict__.update(self.__dict__)
            sub.frame_numbers = self.frame_numbers[key]
            sub.times_s = self.times_s[key]
            sub._positions = self._positions[key]
            return sub
        try:
            k = range(len(self))[key]
        except (IndexError, TypeError):
            raise IndexError(f"frame {key!r} out of range for {len(self)} frames") from None
        return self._read(k)

    def __iter__(self) -> Iterator[np.ndarray]:
        for k in range(len(self)):
            yield self._read(k)

    def frame(self, number: int) -> np.ndarray:
        """Frame with camera frame number ``number``.

        Raises
        ------
        KeyError
            The number is not a kept frame (dropped, or excluded by pairing).
        """
        hits = np.flatnonzero(self.frame_numbers == int(number))
        if hits.size == 0:
            raise KeyError(f"frame number {number} is not in the sequence")
        return self._read(int(hits[0]))

    # -- metadata --
    @property
    def dropped_frames(self) -> list[int]:
        """Frame numbers the camera dropped (missing from both files and lines)."""
        return list(self.report.dropped_frames)

    @property
    def frame_interval_s(self) -> float | None:
        """Median interval between consecutively numbered frames (None if undefined)."""
        return detect_long_intervals(self.frame_numbers, self.times_s)[1]

    @property
    def fps(self) -> float | None:
        """Frame rate from the median frame interval (None with fewer than 2 frames)."""
        interval = self.frame_interval_s
        return None if interval is None else 1.0 / interval

    @property
    def duration_s(self) -> float:
        """Time from the first to the last frame, in seconds."""
        return float(self.times_s[-1] - self.times_s[0]) if len(self) else 0.0

    def info(self) -> dict:
        """Summary as a plain dict: frames, dropped frames, fps, duration, shape, dtype.

        Returns
        -------
        dict
            JSON-ready; ``fps`` is None with fewer than two frames.

        Examples
        --------
        >>> import tempfile, pathlib, tifffile, numpy as np
        >>> from bondlab.io import open_sequence
        >>> p = pathlib.Path(tempfile.mkdtemp()) / "stack.tif"
        >>> tifffile.imwrite(p, np.zeros((6, 4, 5), np.uint16))
        >>> info = open_sequence(p, fps=10.0).info()
        >>> info["frames"], info["shape"], info["dtype"], info["dropped_frames"]
        (6, [4, 5], 'uint16', [])
        """
        report = self.report
        result = {
            "source": self.source,
            "kind": self.kind,
            "frames": len(self),
            "first_frame": int(self.frame_numbers[0]) if len(self) else None,
            "last_frame": int(self.frame_numbers[-1]) if len(self) else None,
            "dropped_frames": self.dropped_frames,
            "fps": self.fps,
            "duration_s": self.duration_s,
            "shape": list(self.shape),
            "dtype": str(self.dtype),
            "timestamps": report.source,
            "timestamp_layout": report.layout,
            "missing_lines": list(report.missing_lines),
            "missing_files": list(report.missing_files),
            "duplicates": list(report.duplicates),
            "backwards": list(report.backwards),
            "long_intervals": list(report.long_intervals),
            "corrections": list(report.corrections),
            "roi": None if self.roi is None else list(self.roi),
            "direction": self.direction,
        }
        if self.px_per_mm_x is not None:
            result["px_per_mm_x"] = self.px_per_mm_x
            result["px_per_mm_y"] = self.px_per_mm_y
            result["px_mm_x"] = self.px_per_mm_x  # the names before px_per_mm, one release
            result["px_mm_y"] = self.px_per_mm_y
        return result

    def close(self) -> None:
        """Release the underlying reader (video capture)."""
        self._reader.close()

    def __enter__(self) -> Sequence:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        return (
            f"Sequence({self.source!r}, kind={self.kind!r}, frames={len(self)}, "
            f"shape={self.shape}, dtype={self.dtype})"
        )

