"""Lazy, memory-bounded IR image sequences: lab folders, multi-page TIFF stacks, videos.

A :class:`Sequence` holds frame numbers, times (s, from the first kept frame), the
timestamp report, and a reader that loads **one frame at a time** on request: a
1000-frame 2448 × 2058 16-bit sequence (10 GB) is never in memory at once.

Sources (docs/design.md, "Sequence folder"):

* a folder of ``<name>NNNNNN.<ext>`` frames (tif, tiff, png, bmp, jpg; 8- or 16-bit
  grayscale), numbered from 000001, plus ``<name>.txt`` timestamps (or a fixed ``fps``);
  files and lines are paired by number (:func:`bondlab.io.timestamps.pair_by_number`);
* a multi-page TIFF stack, with a timestamp file (default ``<stem>.txt`` beside it) or a
  fixed ``fps``; pages pair with lines in order; the file is opened once;
* a video: with the ``video`` extra (PyAV) an AVI, MP4, MKV or MOV, frames indexed by
  demuxing (no decoding at open), cheap seeks (keyframe, then decode forward; a small
  cache); times from a timestamp file, else ``fps``, else the container timestamps
  (``--fps`` wins over the container: high-speed cameras often store a playback rate).
  Without PyAV an AVI is read with OpenCV (frames counted by reading, a backward seek
  re-reads from the start); OpenCV stays a core dependency, it reads PNG/BMP/JPEG frames
  (:func:`read_image`) and writes the synthetic ones;
* frames already in memory or in another reader (pims, imageio): :meth:`Sequence.from_frames`.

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

from bondlab._validate import ARGUMENT
from bondlab.errors import InputError
from bondlab.io.timestamps import (
    TimestampReport,
    detect_long_intervals,
    missing_numbers,
    pair_by_number,
    pair_in_order,
    read_timestamps,
)

__all__ = ["DIRECTIONS", "IMAGE_EXTENSIONS", "VIDEO_EXTENSIONS", "Sequence", "open_sequence",
           "read_image"]

#: Extensions of frame files in a sequence folder (lower case).
IMAGE_EXTENSIONS = ("tif", "tiff", "png", "bmp", "jpg", "jpeg")
#: Extensions of videos: .avi always (PyAV, or OpenCV without the ``video`` extra); the
#: others need PyAV (``pip install bondlab[video]``).
VIDEO_EXTENSIONS = ("avi", "mp4", "mkv", "mov")
#: Directions the front may run in the raw image; frames are turned so it runs along +x.
DIRECTIONS = ("+x", "-x", "+y", "-y")

logger = logging.getLogger(__name__)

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
    """Pages of a multi-page TIFF through one open :class:`tifffile.TiffFile`.

    The file is opened once (pages indexed at open). Uncompressed contiguous pages are
    read straight from their offset into a fresh array (``os.pread`` on the open file: no
    reopen, no memory map that a file truncated later would turn into a bus error);
    other pages are decoded by the open ``TiffFile``.
    """

    def __init__(self, path: Path):
        self.path = path
        self._tif = tif = None
        try:
            with _tifffile_checked(str(path), "a complete multi-page TIFF"):
                tif = tifffile.TiffFile(path)
                pages = list(tif.pages)
                self.byteorder = tif.byteorder
                self.layout = []
                for page in pages:
                    contiguous = None
                    if page.compression == 1 and page.is_contiguous and page.dataoffsets:
                        contiguous = (int(page.dataoffsets[0]), int(sum(page.databytecounts)))
                    self.layout.append((page.shape, page.dtype, contiguous))
        except BaseException as exc:
            if tif is not None:
                tif.close()
            if isinstance(exc, Exception) and not isinstance(exc, InputError):
                raise InputError(str(path), "file", "a readable multi-page TIFF",
                                 got=type(exc).__name__) from None
            raise
        self._tif = tif
        self._pages = pages
        self._fd = tif.filehandle.fileno() if hasattr(tif.filehandle, "fileno") else None
        if not self.layout:
            self.close()
            raise InputError(str(path), "pages", "at least one page", got=0)

    def __len__(self) -> int:
        return len(self.layout)

    def source_of(self, i: int) -> str:
        return f"{self.path} page {i + 1}"

    def _read_contiguous(self, shape, dtype, offset: int, nbytes: int) -> np.ndarray:
        dt = np.dtype(dtype).newbyteorder(self.byteorder)
        count = int(np.prod(shape))
        if nbytes < count * dt.itemsize:
            raise ValueError("short page")
        data = np.empty(count, dtype=dt)
        view = memoryview(data).cast("B")
        done = 0
        while done < view.nbytes:  # pread may return less than asked
            got = os.preadv(self._fd, [view[done:]], offset + done)
            if got <= 0:
                raise ValueError("truncated page")
            done += got
        return data.reshape(shape).astype(np.dtype(dtype).newbyteorder("="), copy=False)

    def read(self, i: int) -> np.ndarray:
        shape, dtype, contiguous = self.layout[i]
        source = self.source_of(i)
        if self._tif is None:
            raise InputError(source, "image", "an open sequence", got="closed")
        try:
            if contiguous and self._fd is not None:
                image = self._read_contiguous(shape, dtype, *contiguous)
            else:
                with _tifffile_checked(source):
                    image = self._pages[i].asarray()
        except InputError:
            raise
        except Exception as exc:
            raise InputError(source, "image", _EXPECTED_IMAGE, got=type(exc).__name__) from None
        return _check_gray(image, source)

    def close(self) -> None:
        if getattr(self, "_tif", None) is not None:
            self._tif.close()
            self._tif = None

    def __del__(self) -> None:  # a Sequence not closed by its user: no ResourceWarning
        self.close()


class _VideoReader:
    """Frames of an AVI through OpenCV, without the ``video`` extra (PyAV): frames
    counted by reading at open, sequential reads cheap, a backward seek re-reads from the
    start."""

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


def _have_pyav() -> bool:
    try:
        import av  # noqa: F401
    except ImportError:
        return False
    return True


def _gray_frame(frame) -> np.ndarray:
    """A decoded PyAV frame as a 2D array of the recorded intensities: a gray frame as
    it is (uint8, or uint16 for 9- to 16-bit gray); the luma plane of a YUV frame as
    stored (no range conversion: the camera's code values); colour (RGB) converted to
    luma by FFmpeg's scaler."""
    name = frame.format.name
    deep = any(d in name for d in ("9", "10", "12", "14", "16"))
    if name.startswith("gray"):
        try:
            image = frame.to_ndarray()  # as decoded: the recorded values, no reformatting
        except (ValueError, TypeError):
            image = None  # a layout PyAV cannot hand over as is (gray16be)
        if image is not None and image.ndim == 2 and image.dtype in _GRAY_DTYPES:
            return image.astype(image.dtype.newbyteorder("="), copy=False)
        return frame.to_ndarray(format="gray16le" if deep else "gray")
    if name.startswith(("yuv", "nv")):
        plane = frame.planes[0]
        dtype = np.dtype("<u2") if deep else np.dtype(np.uint8)
        rows = np.frombuffer(plane, dtype=dtype).reshape(plane.height, -1)
        return rows[:, : plane.width].astype(dtype.newbyteorder("="), copy=True)
    return frame.to_ndarray(format="gray")


class _PyAVReader:
    """Frames of a video (AVI, MP4, MKV, MOV) through PyAV (FFmpeg).

    At open the packets are indexed by demuxing, without decoding (the frame count and
    the keyframes), and the first frame is decoded. Container timestamps (``pts`` ×
    ``time_base``) are kept as :attr:`times_s` when every frame has its own (without,
    frames are counted in output order and a backward seek decodes from the start; the
    times then need a timestamp file or ``fps``). A read continues
    decoding forward when the frame is ahead of the decoder without a keyframe in
    between; otherwise it seeks to the last keyframe at or before the frame and decodes
    forward. The last few decoded frames are cached.
    """

    CACHE = 8

    def __init__(self, path: Path):
        import av

        self.path = path
        self._container = None
        said: list[str] = []
        try:
            with _native_stderr(said):
                container = av.open(str(path))
        except (av.FFmpegError, OSError, ValueError) as exc:
            raise InputError(str(path), "file", "a video FFmpeg can open (AVI, MP4, MKV)",
                             got=_decoder_said(said) or _one_line(exc)) from None
        self._container = container
        try:
            self._index(av)
        except BaseException:
            self.close()
            raise

    def _index(self, av) -> None:
        container, path = self._container, self.path
        if not container.streams.video:
            raise InputError(str(path), "streams", "a video stream", got="none")
        stream = self._stream = container.streams.video[0]
        pts, keys = [], []
        try:
            for packet in container.demux(stream):
                if packet.size == 0:
                    continue  # the flush packet
                pts.append(packet.pts)
                keys.append(bool(packet.is_keyframe))
        except (av.FFmpegError, ValueError):
            pass  # a damaged tail: the frames before it stay readable
        if not pts:
            raise InputError(str(path), "frames", "at least one readable video frame", got=0)
        self.times_s = None
        pts_sorted = np.sort(np.asarray([-1 if p is None else p for p in pts], np.int64))
        if all(p is not None for p in pts) and np.all(np.diff(pts_sorted) > 0):
            order = np.argsort(np.asarray(pts, dtype=np.int64), kind="stable")
            self._pts = pts_sorted
            self._is_key = np.asarray(keys, dtype=bool)[order]
            if stream.time_base is not None:
                self.times_s = pts_sorted * float(stream.time_base)
        else:
            # missing or repeated timestamps (a 1 ms container clock at 1700 frames/s):
            # frames by output order, a backward seek decodes again from the start
            self._pts = None
            self._is_key = np.zeros(len(pts), dtype=bool)
            self._is_key[0] = True
        self._slot = {} if self._pts is None else {int(p): k for k, p in enumerate(self._pts)}
        self.count = len(pts)
        self._cache: dict[int, np.ndarray] = {}
        self._decoder = None
        self._pos = -1  # index of the last frame the decoder gave
        try:
            self.read(0)
        except InputError as exc:
            raise InputError(str(path), "frames", "at least one readable video frame",
                             got=exc.got) from None

    def __len__(self) -> int:
        return self.count

    def source_of(self, i: int) -> str:
        return f"{self.path} frame {i + 1}"

    def _seek(self, i: int) -> None:
        """Position the decoder before frame ``i``: at its keyframe, or at the start."""
        keys = np.flatnonzero(self._is_key[: i + 1])
        k = int(keys[-1]) if keys.size else 0
        target = 0 if self._pts is None else int(self._pts[k])
        self._container.seek(target, stream=self._stream, backward=True, any_frame=False)
        self._decoder = self._container.decode(self._stream)
        self._pos = k - 1

    def _ahead_without_key(self, i: int) -> bool:
        if self._decoder is None or i <= self._pos:
            return False
        return not self._is_key[self._pos + 1: i + 1].any()

    def read(self, i: int) -> np.ndarray:
        import av

        if i in self._cache:
            return self._cache[i]
        if self._container is None:
            raise InputError(self.source_of(i), "image", "an open video", got="closed")
        try:
            if not self._ahead_without_key(i):
                self._seek(i)
            for frame in self._decoder:
                k = self._pos + 1 if self._pts is None else self._slot.get(frame.pts)
                if k is None:
                    continue
                self._pos = k
                image = _gray_frame(frame)
                self._cache[k] = image
                if len(self._cache) > self.CACHE:
                    self._cache.pop(next(iter(self._cache)))
                if k >= i:
                    break
        except (av.FFmpegError, ValueError) as exc:
            self._decoder = None
            raise InputError(self.source_of(i), "image", "a decodable video frame",
                             got="decoder: " + _one_line(exc)[:100]) from None
        if i not in self._cache:
            self._decoder = None
            raise InputError(self.source_of(i), "image", "a decodable video frame",
                             got="no such frame in the stream")
        return _check_gray(self._cache[i], self.source_of(i))

    def close(self) -> None:
        if getattr(self, "_container", None) is not None:
            self._container.close()
            self._container = None

    def __del__(self) -> None:
        self.close()


def _one_line(exc) -> str:
    return " ".join(str(exc).split())


class _ArrayReader:
    """Frames of an in-memory sequence: a list of arrays, a 3D array, a pims or imageio
    reader (anything with ``len`` and integer indexing)."""

    def __init__(self, frames, source: str):
        self.frames = frames
        self.source = source

    def __len__(self) -> int:
        return len(self.frames)

    def source_of(self, i: int) -> str:
        return f"{self.source} frame {i + 1}"

    def read(self, i: int) -> np.ndarray:
        image = np.asarray(self.frames[i])
        if image.ndim != 2:
            raise InputError(self.source_of(i), "image", "one 2D grayscale frame",
                             got=f"shape {image.shape}")
        if not (np.issubdtype(image.dtype, np.integer) or np.issubdtype(image.dtype,
                                                                        np.floating)):
            raise InputError(self.source_of(i), "image", "integer or float pixels",
                             got=str(image.dtype))
        return image

    def close(self) -> None:
        close = getattr(self.frames, "close", None)
        if callable(close):
            close()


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
        ``"folder"``, ``"stack"``, ``"video"`` or ``"frames"`` (:meth:`from_frames`).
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
                    roi=None, direction: str = "+x", px_mm=None) -> Sequence:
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
        roi, direction, px_mm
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
        >>> seq = Sequence.from_frames(frames, [0.5, 0.6, 0.7, 0.8, 0.9], px_mm=10.0)
        >>> len(seq), seq.shape, round(seq.fps, 6), seq.times_s[1].round(6)
        (5, (4, 6), 10.0, np.float64(0.1))
        """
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
                   kind="frames", roi=roi, direction=direction, px_mm=px_mm)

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
            raise InputError(ARGUMENT, "fps", "a positive frame rate", got=fps)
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


def _container_times(reader, path: Path):
    """Frame numbers, times and report from a video's container timestamps."""
    times = np.asarray(reader.times_s, dtype=np.float64)
    numbers = np.arange(1, times.size + 1, dtype=np.int64)
    report = TimestampReport(source=f"{path} (container timestamps)", layout="container",
                             n_lines=0, n_files=int(times.size), n_frames=int(times.size))
    report.long_intervals = detect_long_intervals(numbers, times)[0]
    return numbers, times, report


def _open_indexed(reader, path: Path, kind: str, *, fps, timestamps, **kwargs) -> Sequence:
    stamp_path = _stamp_file(path, timestamps)
    table = read_timestamps(stamp_path) if stamp_path is not None else None
    if table is None and fps is None and getattr(reader, "times_s", None) is not None:
        numbers, times, report = _container_times(reader, path)
    else:
        numbers, times, report = pair_in_order(len(reader), table, fps=fps, source=str(path))
    first = reader.read(0)
    return Sequence(
        reader, numbers, times - times[0], report, positions=np.arange(len(reader)),
        raw_shape=first.shape, dtype=first.dtype, source=str(path), kind=kind, **kwargs,
    )


def _log_report(seq: Sequence) -> Sequence:
    """Log what the pairing of frames and timestamps noticed (dropped frames, gaps)."""
    report = seq.report
    if not report.clean:
        logger.warning("%s: %d frame(s) kept, dropped %s, missing lines %s, missing files %s, "
                       "long intervals at %s", report.source, report.n_frames,
                       report.dropped_frames, report.missing_lines, report.missing_files,
                       report.long_intervals)
    return seq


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
    return _log_report(_open_path(Path(path), fps=fps, timestamps=timestamps, name=name,
                                  roi=roi, direction=direction, px_mm=px_mm))


def _open_path(path: Path, *, fps, timestamps, name, roi, direction, px_mm) -> Sequence:
    """:func:`open_sequence` on a folder, a stack, a video or one frame of a folder."""
    kwargs = {"roi": roi, "direction": direction, "px_mm": px_mm}
    if path.is_dir():
        return _open_folder(path, fps=fps, timestamps=timestamps, name=name, **kwargs)
    if not path.exists():
        raise InputError(str(path), "path", "an existing folder, TIFF stack or AVI")
    ext = path.suffix.lower().lstrip(".")
    if ext in VIDEO_EXTENSIONS and (ext == "avi" or _have_pyav()):
        reader = _PyAVReader(path) if _have_pyav() else _VideoReader(path)
        try:
            return _open_indexed(reader, path, "video", fps=fps, timestamps=timestamps,
                                 **kwargs)
        except BaseException:
            reader.close()
            raise
    if ext in ("tif", "tiff"):
        reader = _StackReader(path)
        match = _FRAME_NAME.match(path.name)
        if len(reader) == 1 and match:
            reader.close()
            return _open_folder(
                path.parent, fps=fps, timestamps=timestamps, name=match["name"], **kwargs
            )
        try:
            return _open_indexed(reader, path, "stack", fps=fps, timestamps=timestamps,
                                 **kwargs)
        except BaseException:
            reader.close()
            raise
    if _FRAME_NAME.match(path.name):
        return _open_folder(
            path.parent, fps=fps, timestamps=timestamps, name=_FRAME_NAME.match(path.name)["name"],
            **kwargs,
        )
    raise InputError(str(path), "path", "a folder, a .tif/.tiff stack or an .avi (or "
                     + ", ".join(f".{e}" for e in VIDEO_EXTENSIONS[1:])
                     + " with bondlab[video])", got=ext)
