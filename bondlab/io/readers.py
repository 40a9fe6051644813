"""Frame readers, one per source format: a folder (one file a frame), a multi-page TIFF,
a video (PyAV, or OpenCV for an AVI) and frames already in memory. Each reads **one frame
at a time**, by position, for :class:`bondlab.io.frames.Sequence`.

The readers are internal: open a source with :func:`bondlab.io.open_sequence`.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

import cv2
import numpy as np
import tifffile

from bondlab.errors import InputError
from bondlab.io.images import (
    _EXPECTED_IMAGE,
    _GRAY_DTYPES,
    _check_gray,
    _decoder_said,
    _native_stderr,
    _tifffile_checked,
    read_image,
)

if TYPE_CHECKING:
    from av.container import InputContainer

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
        self._tif: tifffile.TiffFile | None = None
        tif = None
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

    def _read_contiguous(self, fd: int, shape, dtype, offset: int, nbytes: int) -> np.ndarray:
        dt = np.dtype(dtype).newbyteorder(self.byteorder)
        count = int(np.prod(shape))
        if nbytes < count * dt.itemsize:
            raise ValueError("short page")
        data = np.empty(count, dtype=dt)
        view = data.data.cast("B")
        done = 0
        while done < view.nbytes:  # pread may return less than asked
            got = os.preadv(fd, [view[done:]], offset + done)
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
                image = self._read_contiguous(self._fd, shape, dtype, *contiguous)
            else:
                with _tifffile_checked(source):
                    image = self._pages[i].asarray()
        except InputError:
            raise
        except Exception as exc:
            raise InputError(source, "image", _EXPECTED_IMAGE, got=type(exc).__name__) from None
        return _check_gray(image, source)

    def close(self) -> None:
        tif = getattr(self, "_tif", None)
        if tif is not None:
            tif.close()
            self._tif = None

    def __del__(self) -> None:  # a Sequence not closed by its user: no ResourceWarning
        self.close()


class _VideoReader:
    """Frames of an AVI through OpenCV, without the ``video`` extra (PyAV): frames
    counted by reading at open, sequential reads cheap, a backward seek re-reads from the
    start."""

    def __init__(self, path: Path):
        self.path = path
        self._capture: cv2.VideoCapture | None = None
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
            capture = self._capture
            if capture is None or i < self._position:
                self.close()
                capture = self._capture = cv2.VideoCapture(str(self.path))
                self._position = 0
            while self._position < i:
                if not capture.grab():
                    break
                self._position += 1
            ok, image = capture.read()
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
        self._container: InputContainer | None = None
        said: list[str] = []
        try:
            with _native_stderr(said):
                container = av.open(str(path))
        except (av.FFmpegError, OSError, ValueError) as exc:
            raise InputError(str(path), "file", "a video FFmpeg can open (AVI, MP4, MKV)",
                             got=_decoder_said(said) or _one_line(exc)) from None
        self._container = container
        try:
            self._index(av, container)
        except BaseException:
            self.close()
            raise

    def _index(self, av, container: InputContainer) -> None:
        path = self.path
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
        self.times_s: np.ndarray | None = None
        self._pts: np.ndarray | None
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
        self._decoder: Iterator[Any] | None = None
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

    def _seek(self, container: InputContainer, i: int) -> Iterator[Any]:
        """Position the decoder before frame ``i``: at its keyframe, or at the start."""
        keys = np.flatnonzero(self._is_key[: i + 1])
        k = int(keys[-1]) if keys.size else 0
        target = 0 if self._pts is None else int(self._pts[k])
        container.seek(target, stream=self._stream, backward=True, any_frame=False)
        decoder = self._decoder = container.decode(self._stream)
        self._pos = k - 1
        return decoder

    def _ahead_without_key(self, i: int) -> bool:
        if self._decoder is None or i <= self._pos:
            return False
        return not self._is_key[self._pos + 1: i + 1].any()

    def read(self, i: int) -> np.ndarray:
        import av

        if i in self._cache:
            return self._cache[i]
        container = self._container
        if container is None:
            raise InputError(self.source_of(i), "image", "an open video", got="closed")
        try:
            decoder = self._decoder
            if decoder is None or not self._ahead_without_key(i):  # (None: not ahead)
                decoder = self._seek(container, i)
            for frame in decoder:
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
        container = getattr(self, "_container", None)
        if container is not None:
            container.close()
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

