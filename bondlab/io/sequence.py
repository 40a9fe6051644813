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

Where the code is: :mod:`bondlab.io.images` (one image file), :mod:`bondlab.io.readers`
(one reader per format), :mod:`bondlab.io.frames` (the :class:`Sequence` type) and this
module (finding the frames and their timestamps, and opening the right reader).
"""

from __future__ import annotations

import logging
import math
import re
from pathlib import Path

import numpy as np
import tifffile  # noqa: F401  (the readers' TIFF library: tests reach it from here)

from bondlab._validate import ARGUMENT
from bondlab.errors import InputError
from bondlab.io.dialects import read_timestamps
from bondlab.io.frames import DIRECTIONS, Sequence, pixel_scale_argument
from bondlab.io.images import IMAGE_EXTENSIONS, read_image
from bondlab.io.pairing import (
    TimestampReport,
    detect_long_intervals,
    missing_numbers,
    pair_by_number,
    pair_in_order,
)
from bondlab.io.readers import (  # _have_pyav looked up here: bench/io.py replaces it
    _FolderReader,
    _have_pyav,
    _PyAVReader,
    _StackReader,
    _VideoReader,
)

__all__ = ["DIRECTIONS", "IMAGE_EXTENSIONS", "VIDEO_EXTENSIONS", "Sequence", "open_sequence",
           "read_image"]

#: Extensions of videos: .avi always (PyAV, or OpenCV without the ``video`` extra); the
#: others need PyAV (``pip install bondlab[video]``).
VIDEO_EXTENSIONS = ("avi", "mp4", "mkv", "mov")

logger = logging.getLogger(__name__)

_FRAME_NAME = re.compile(
    r"^(?P<name>.*?)(?P<number>\d{6,})\.(?P<ext>" + "|".join(IMAGE_EXTENSIONS) + r")$",
    re.IGNORECASE,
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
    px_per_mm=None,
    mm_per_px=None,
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
    px_per_mm : float, (float, float) or Calibration, optional
        The pixel scale, pixels per mm (raw x and y), kept as metadata.
    mm_per_px : float or (float, float), optional
        Or the pixel size in mm per pixel (as ``bondlab track --mm-per-px``); at most one
        of ``px_per_mm`` and ``mm_per_px``.
    px_mm : optional
        Deprecated name of ``px_per_mm`` (pixels per mm), for one release.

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
    px_per_mm = pixel_scale_argument("open_sequence", px_per_mm, mm_per_px, px_mm)
    return _log_report(_open_path(Path(path), fps=fps, timestamps=timestamps, name=name,
                                  roi=roi, direction=direction, px_per_mm=px_per_mm))


def _open_path(path: Path, *, fps, timestamps, name, roi, direction, px_per_mm) -> Sequence:
    """:func:`open_sequence` on a folder, a stack, a video or one frame of a folder."""
    kwargs = {"roi": roi, "direction": direction, "px_per_mm": px_per_mm}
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
        stack = _StackReader(path)
        match = _FRAME_NAME.match(path.name)
        if len(stack) == 1 and match:
            stack.close()
            return _open_folder(
                path.parent, fps=fps, timestamps=timestamps, name=match["name"], **kwargs
            )
        try:
            return _open_indexed(stack, path, "stack", fps=fps, timestamps=timestamps,
                                 **kwargs)
        except BaseException:
            stack.close()
            raise
    match = _FRAME_NAME.match(path.name)
    if match:
        return _open_folder(
            path.parent, fps=fps, timestamps=timestamps, name=match["name"], **kwargs
        )
    raise InputError(str(path), "path", "a folder, a .tif/.tiff stack or an .avi (or "
                     + ", ".join(f".{e}" for e in VIDEO_EXTENSIONS[1:])
                     + " with bondlab[video])", got=ext)
