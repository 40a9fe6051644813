"""Lazy, memory-bounded IR image sequences: lab folders, multi-page TIFF stacks and AVI.

A :class:`Sequence` holds frame numbers, times (s, from the first kept frame), the
timestamp report, and a reader that loads **one frame at a time** on request: a
1000-frame 2448 × 2058 16-bit sequence (10 GB) is never in memory at once.

Sources (DESIGN.md, "Sequence folder"):

* a folder of ``<name>NNNNNN.<ext>`` frames (tif, tiff, png, bmp, jpg; 8- or 16-bit
  grayscale), numbered from 000001, plus ``<name>.txt`` timestamps (or a fixed ``fps``);
  files and lines are paired by number (:func:`bondlab.io.timestamps.pair_by_number`);
* a multi-page TIFF stack, with a timestamp file (default ``<stem>.txt`` beside it) or a
  fixed ``fps``; pages pair with lines in order;
* an AVI (OpenCV), frames counted by reading, times from a timestamp file or ``fps``.

Frames can be cropped to a region of interest and re-oriented so that the bonding front
runs along +x (left to right) whatever the camera orientation.
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
import re
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

import cv2
import numpy as np
import tifffile

from bondlab.errors import InputError
from bondlab.io.timestamps import (
    TimestampReport,
    detect_long_intervals,
    missing_numbers,
    pair_by_number,
    pair_in_order,
    read_timestamps,
)

__all__ = ["DIRECTIONS", "IMAGE_EXTENSIONS", "Sequence", "open_sequence", "read_image"]

#: Extensions of frame files in a sequence folder (lower case).
IMAGE_EXTENSIONS = ("tif", "tiff", "png", "bmp", "jpg", "jpeg")
#: Directions the front may run in the raw image; frames are turned so it runs along +x.
DIRECTIONS = ("+x", "-x", "+y", "-y")

_FRAME_NAME = re.compile(
    r"^(?P<name>.*?)(?P<number>\d{6,})\.(?P<ext>" + "|".join(IMAGE_EXTENSIONS) + r")$",
    re.IGNORECASE,
)
_GRAY_DTYPES = (np.dtype(np.uint8), np.dtype(np.uint16))
_EXPECTED_IMAGE = "a readable 8- or 16-bit grayscale image"


class _LogRecords(logging.Handler):
    def __init__(self):
        super().__init__(logging.WARNING)
        self.messages: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.messages.append(re.sub(r"^<[^>]*>\s*", "", record.getMessage()))


@contextlib.contextmanager
def _tifffile_checked(source: str, expected: str = _EXPECTED_IMAGE) -> Iterator[None]:
    """Refuse a TIFF that tifffile only warns about (a truncated stack loses its last
    pages with an "invalid page offset" log line and no exception): one InputError line
    instead of the log lines on stderr."""
    logger = logging.getLogger("tifffile")
    handler = _LogRecords()
    propagate = logger.propagate
    logger.addHandler(handler)
    logger.propagate = False
    try:
        yield
    finally:
        logger.removeHandler(handler)
        logger.propagate = propagate
    if handler.messages:
        raise InputError(source, "file", expected,
                         got=f"truncated or corrupt TIFF ({handler.messages[0]})")


@contextlib.contextmanager
def _native_stderr(lines: list[str]) -> Iterator[None]:
    """Collect what native code (OpenCV, FFmpeg) writes on file descriptor 2 into
    ``lines`` instead of the terminal: a bad video is one InputError line, not a page
    of decoder messages."""
    with contextlib.suppress(AttributeError, OSError, ValueError):
        sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile() as capture:
        os.dup2(capture.fileno(), 2)
        try:
            yield
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            capture.seek(0)
            text = capture.read().decode("utf-8", errors="replace")
            lines.extend(line.strip() for line in text.splitlines() if line.strip())


def _decoder_said(lines: list[str]) -> str | None:
    if not lines:
        return None
    return "decoder: " + re.sub(r"^\[[^\]]*@ 0x[0-9a-fA-F]+\]\s*", "", lines[0])[:100]


def _check_gray(image: np.ndarray | None, source: str) -> np.ndarray:
    if image is None:
        raise InputError(source, "image", _EXPECTED_IMAGE, got="unreadable or truncated file")
    if image.ndim != 2:
        raise InputError(source, "image", "one 2D grayscale frame", got=f"shape {image.shape}")
    if image.dtype not in _GRAY_DTYPES:
        raise InputError(source, "image", "uint8 or uint16 pixels", got=str(image.dtype))
    return image


def read_image(path: str | Path) -> np.ndarray:
    """Read one 8- or 16-bit grayscale image (TIFF with tifffile, others with OpenCV).

    Parameters
    ----------
    path : str or Path
        Image file (tif, tiff, png, bmp, jpg).

    Returns
    -------
    ndarray of uint8 or uint16, shape (rows, cols)

    Raises
    ------
    InputError
        Missing, corrupt or truncated file; not 2D grayscale; not 8/16-bit.

    Examples
    --------
    >>> import tempfile, pathlib, tifffile, numpy as np
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "a000001.tif"
    >>> tifffile.imwrite(p, np.zeros((4, 6), np.uint16))
    >>> read_image(p).shape
    (4, 6)
    """
    path = Path(path)
    source = str(path)
    if not path.is_file():
        raise InputError(source, "file", "an existing image file")
    ext = path.suffix.lower().lstrip(".")
    image = None
    if ext in ("tif", "tiff"):
        try:
            with _tifffile_checked(source):
                image = tifffile.imread(path)
        except InputError:
            raise
        except Exception as exc:  # tifffile raises many types on corrupt files
            raise InputError(source, "image", _EXPECTED_IMAGE, got=type(exc).__name__) from None
    elif ext in IMAGE_EXTENSIONS:
        image = cv2.imread(source, cv2.IMREAD_UNCHANGED)
    else:
        raise InputError(source, "extension", f"one of {IMAGE_EXTENSIONS}", got=ext)
    return _check_gray(image, source)


# -- readers: one frame at a time, by position ----------------------------------------


class _FolderReader:
    """Frames stored one per file."""

    def __init__(self, paths: list[Path]):
        self.paths = paths
        self._held: tuple[int, np.ndarray] | None = None

    def source_of(self, i: int) -> str:
        return str(self.paths[i])

    def read_first(self, i: int) -> np.ndarray:
        """Read frame ``i`` and hold it for the next ``read(i)`` (one frame at most)."""
        image = self.read(i)
        self._held = (i, image)
        return image

    def read(self, i: int) -> np.ndarray:
        if self._held is not None:
            held_i, image = self._held
            self._held = None
            if held_i == i:
                return image
        path = self.paths[i]
        ext = path.suffix.lower()
        if ext in (".tif", ".tiff"):
            try:
                with _tifffile_checked(str(path)):
                    image = tifffile.imread(path)
            except InputError:
                raise
            except Exception as exc:
                raise InputError(
                    str(path), "image", _EXPECTED_IMAGE, got=type(exc).__name__
                ) from None
            return _check_gray(image, str(path))
        return read_image(path)

    def close(self) -> None:
        return None


class _StackReader:
    """Pages of a multi-page TIFF; contiguous pages are read straight from their offset."""

    def __init__(self, path: Path):
        self.path = path
        try:
            with _tifffile_checked(str(path), "a complete multi-page TIFF"), \
                    tifffile.TiffFile(path) as tif:
                pages = list(tif.pages)
                self.byteorder = tif.byteorder
                self.layout = []
                for page in pages:
                    contiguous = None
                    if page.compression == 1 and page.is_contiguous and page.dataoffsets:
                        contiguous = (int(page.dataoffsets[0]), int(sum(page.databytecounts)))
                    self.layout.append((page.shape, page.dtype, contiguous))
        except InputError:
            raise
        except Exception as exc:
            raise InputError(
                str(path), "file", "a readable multi-page TIFF", got=type(exc).__name__
            ) from None
        if not self.layout:
            raise InputError(str(path), "pages", "at least one page", got=0)

    def __len__(self) -> int:
        return len(self.layout)

    def source_of(self, i: int) -> str:
        return f"{self.path} page {i + 1}"

    def read(self, i: int) -> np.ndarray:
        shape, dtype, contiguous = self.layout[i]
        source = self.source_of(i)
        try:
            if contiguous:
                offset, nbytes = contiguous
                dt = np.dtype(dtype).newbyteorder(self.byteorder)
                count = int(np.prod(shape))
                if nbytes < count * dt.itemsize:
                    raise ValueError("short page")
                with open(self.path, "rb") as handle:
                    handle.seek(offset)
                    data = np.fromfile(handle, dtype=dt, count=count)
                if data.size != count:
                    raise ValueError("truncated page")
                image = data.reshape(shape).astype(np.dtype(dtype).newbyteorder("="), copy=False)
            else:
                with _tifffile_checked(source):
                    image = tifffile.imread(self.path, key=i)
        except InputError:
            raise
        except Exception as exc:
            raise InputError(source, "image", _EXPECTED_IMAGE, got=type(exc).__name__) from None
        return _check_gray(image, source)

    def close(self) -> None:
        return None


class _VideoReader:
    """Frames of an AVI through OpenCV; sequential reads are cheap, seeks re-read."""

    def __init__(self, path: Path):
        self.path = path
        self._capture = None
        self._position = 0
        said: list[str] = []
        with _native_stderr(said):
            capture = cv2.VideoCapture(str(path))
            opened = capture.isOpened()
            count = 0
            while opened and capture.grab():  # count frames by reading: the header can lie
                count += 1
            capture.release()
        if not opened:
            raise InputError(str(path), "file", "a video OpenCV can open (AVI)",
                             got=_decoder_said(said))
        if count == 0:
            raise InputError(str(path), "frames", "at least one readable video frame",
                             got=_decoder_said(said) or 0)
        self.count = count

    def __len__(self) -> int:
        return self.count

    def source_of(self, i: int) -> str:
        return f"{self.path} frame {i + 1}"

    def read(self, i: int) -> np.ndarray:
        said: list[str] = []
        with _native_stderr(said):
            if self._capture is None or i < self._position:
                self.close()
                self._capture = cv2.VideoCapture(str(self.path))
                self._position = 0
            while self._position < i:
                if not self._capture.grab():
                    break
                self._position += 1
            ok, image = self._capture.read()
        if not ok:
            raise InputError(self.source_of(i), "image", "a decodable video frame",
                             got=_decoder_said(said))
        self._position += 1
        if image.ndim == 3:
            image = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
        return _check_gray(image, self.source_of(i))

    def close(self) -> None:
        if self._capture is not None:
            self._capture.release()
            self._capture = None


# -- the sequence ------------------------------------------------------------------------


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


def _parse_px_mm(px_mm, source: str) -> tuple[float | None, float | None]:
    if px_mm is None:
        return None, None
    if hasattr(px_mm, "px_mm_x"):
        values = (px_mm.px_mm_x, px_mm.px_mm_y)
    elif np.ndim(px_mm) == 0:
        values = (px_mm, px_mm)
    else:
        values = tuple(px_mm)
    try:
        px_x, px_y = (float(v) for v in values)
    except (TypeError, ValueError):
        raise InputError(source, "px_mm", "a positive number or (px_mm_x, px_mm_y)") from None
    if not (math.isfinite(px_x) and math.isfinite(px_y) and px_x > 0 and px_y > 0):
        raise InputError(source, "px_mm", "positive finite pixels per mm", got=px_mm)
    return px_x, px_y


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
        ``"folder"``, ``"stack"`` or ``"video"``.
    px_mm_x, px_mm_y : float or None
        Pixels per mm along the (oriented) x and y axes, when known.
    calibration : object or None
        The calibration record given as ``px_mm`` (e.g. a
        :class:`~bondlab.io.calibration.Calibration`), kept for provenance.

    Examples
    --------
    >>> import tempfile, pathlib, tifffile, numpy as np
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
        px_mm=None,
    ):
        if direction not in DIRECTIONS:
            raise InputError(source, "direction", f"one of {DIRECTIONS}", got=direction)
        self._reader = reader
        self.frame_numbers = np.asarray(frame_numbers, dtype=np.int64)
        self.times_s = np.asarray(times_s, dtype=np.float64)
        self.report = report
        self._positions = np.asarray(positions, dtype=np.int64)
        self.raw_shape = tuple(int(v) for v in raw_shape)
        self.dtype = np.dtype(dtype)
        self.source = str(source)
        self.kind = kind
        self.roi = _parse_roi(roi, self.raw_shape, self.source)
        self.direction = direction
        self.calibration = px_mm if hasattr(px_mm, "px_mm_x") else None
        self.px_mm_x, self.px_mm_y = _parse_px_mm(px_mm, self.source)
        if direction in ("+y", "-y") and self.px_mm_x is not None:
            self.px_mm_x, self.px_mm_y = self.px_mm_y, self.px_mm_x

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
        if self.px_mm_x is not None:
            result["px_mm_x"] = self.px_mm_x
            result["px_mm_y"] = self.px_mm_y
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


# -- opening ----------------------------------------------------------------------------


def _scan_folder(folder: Path, name: str | None) -> tuple[str, list[int], list[Path]]:
    groups: dict[str, list[tuple[int, Path, str]]] = {}
    for path in sorted(folder.iterdir()):
        match = _FRAME_NAME.match(path.name)
        if match and path.is_file():
            groups.setdefault(match["name"], []).append(
                (int(match["number"]), path, match["ext"].lower())
            )
    if name is not None:
        groups = {k: v for k, v in groups.items() if k == name}
    if not groups:
        wanted = f"{name}NNNNNN" if name is not None else "<name>NNNNNN"
        raise InputError(
            str(folder), "frames", f"image files named {wanted}.<{'|'.join(IMAGE_EXTENSIONS)}>",
            got="none found",
        )
    if len(groups) > 1:
        raise InputError(
            str(folder), "frames", "one sequence name per folder (or give name=)",
            got=sorted(groups),
        )
    (seq_name, entries), = groups.items()
    exts = sorted({ext for _, _, ext in entries})
    if len(exts) > 1:
        raise InputError(str(folder), "extensions", "one image format per sequence", got=exts)
    numbers = [n for n, _, _ in entries]
    if len(set(numbers)) != len(numbers):
        dup = sorted({n for n in numbers if numbers.count(n) > 1})
        raise InputError(str(folder), "frame numbers", "each number once", got=dup)
    return seq_name, numbers, [p for _, p, _ in entries]


def _open_folder(folder: Path, *, fps, timestamps, name, **kwargs) -> Sequence:
    seq_name, numbers, paths = _scan_folder(folder, name)
    reader = _FolderReader(paths)
    order = np.argsort(numbers, kind="stable")
    first = reader.read_first(int(order[0]))  # held: the first frame is not read twice
    stamp_path = Path(timestamps) if timestamps is not None else folder / f"{seq_name}.txt"
    if stamp_path.is_file() or timestamps is not None:
        table = read_timestamps(stamp_path)
        kept, times, positions, report = pair_by_number(numbers, table)
    else:
        if fps is None:
            raise InputError(
                str(folder), "timestamps", f"a timestamp file {seq_name}.txt or a fixed fps",
                got="neither",
            )
        if not (math.isfinite(fps) and fps > 0):
            raise InputError("--fps", "fps", "a positive frame rate", got=fps)
        positions = np.argsort(numbers, kind="stable")
        kept = np.asarray(numbers, dtype=np.int64)[positions]
        times = (kept - 1) / float(fps)  # frame NNNNNN at (NNNNNN - 1)/fps
        report = TimestampReport(
            source=f"fps={fps:g}", layout="fps", n_lines=0, n_files=len(kept),
            n_frames=len(kept), dropped_frames=missing_numbers(kept),
        )
    return Sequence(
        reader, kept, times - times[0], report, positions=positions, raw_shape=first.shape,
        dtype=first.dtype, source=str(folder), kind="folder", **kwargs,
    )


def _stamp_file(path: Path, timestamps) -> Path | None:
    if timestamps is not None:
        return Path(timestamps)
    candidate = path.with_suffix(".txt")
    return candidate if candidate.is_file() else None


def _open_indexed(reader, path: Path, kind: str, *, fps, timestamps, **kwargs) -> Sequence:
    stamp_path = _stamp_file(path, timestamps)
    table = read_timestamps(stamp_path) if stamp_path is not None else None
    numbers, times, report = pair_in_order(len(reader), table, fps=fps, source=str(path))
    first = reader.read(0)
    return Sequence(
        reader, numbers, times - times[0], report, positions=np.arange(len(reader)),
        raw_shape=first.shape, dtype=first.dtype, source=str(path), kind=kind, **kwargs,
    )


def open_sequence(
    path: str | Path,
    *,
    fps: float | None = None,
    timestamps: str | Path | None = None,
    name: str | None = None,
    roi=None,
    direction: str = "+x",
    px_mm=None,
) -> Sequence:
    """Open a sequence folder, a multi-page TIFF or an AVI, lazily.

    Parameters
    ----------
    path : str or Path
        A folder of ``<name>NNNNNN.<ext>`` frames, one frame of such a folder, a
        multi-page ``.tif``/``.tiff`` stack, or an ``.avi``.
    fps : float, optional
        Fixed frame rate, used only when there is no timestamp file.
    timestamps : str or Path, optional
        Timestamp file; default ``<name>.txt`` in the folder, or ``<stem>.txt`` beside a
        stack or video.
    name : str, optional
        Sequence name when a folder holds several.
    roi : (x0, y0, x1, y1), optional
        Half-open pixel bounds in the raw image.
    direction : {"+x", "-x", "+y", "-y"}, optional
        Direction the front runs in the raw image (+y = towards higher rows); frames are
        turned so it runs along +x.
    px_mm : float, (float, float) or Calibration, optional
        Pixels per mm (raw x and y); kept as metadata.

    Returns
    -------
    Sequence

    Raises
    ------
    InputError
        Missing path, empty folder, mixed extensions, several names, unreadable first
        frame, unreadable timestamp line, timestamps that cannot be paired.

    Examples
    --------
    >>> import tempfile, pathlib, tifffile, numpy as np
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "stack.tif"
    >>> tifffile.imwrite(p, np.zeros((5, 8, 10), np.uint8))
    >>> seq = open_sequence(p, fps=12.5, direction="+y")
    >>> seq.shape, len(seq), round(seq.duration_s, 3)
    ((10, 8), 5, 0.32)
    """
    path = Path(path)
    kwargs = {"roi": roi, "direction": direction, "px_mm": px_mm}
    if path.is_dir():
        return _open_folder(path, fps=fps, timestamps=timestamps, name=name, **kwargs)
    if not path.exists():
        raise InputError(str(path), "path", "an existing folder, TIFF stack or AVI")
    ext = path.suffix.lower().lstrip(".")
    if ext == "avi":
        return _open_indexed(
            _VideoReader(path), path, "video", fps=fps, timestamps=timestamps, **kwargs
        )
    if ext in ("tif", "tiff"):
        reader = _StackReader(path)
        match = _FRAME_NAME.match(path.name)
        if len(reader) == 1 and match:
            return _open_folder(
                path.parent, fps=fps, timestamps=timestamps, name=match["name"], **kwargs
            )
        return _open_indexed(reader, path, "stack", fps=fps, timestamps=timestamps, **kwargs)
    if _FRAME_NAME.match(path.name):
        return _open_folder(
            path.parent, fps=fps, timestamps=timestamps, name=_FRAME_NAME.match(path.name)["name"],
            **kwargs,
        )
    raise InputError(str(path), "path", "a folder, a .tif/.tiff stack or an .avi", got=ext)
