"""Write a synthetic recording in the lab folder format, with its ground truth.

``render_sequence(spec, folder)`` writes (docs/design.md, "Sequence folder"):

* ``<name>NNNNNN.<ext>`` for every frame the camera kept (dropped frames really missing);
* ``<name>.txt``: one timestamp line per kept frame (recorded time = true time + jitter);
* ``truth.json``: px_per_mm_x/y (pixels per mm), true velocity, beam edges, measuring
  lines, dropped frame numbers, and per kept frame the true time, recorded time and true
  contact-line position on every measuring line (m and px).

Everything is seeded by ``spec.seed``: the same spec writes the same bytes.
"""

from __future__ import annotations

import json
import os
import re
from dataclasses import fields
from pathlib import Path

import cv2
import numpy as np
import tifffile

from bondlab.errors import InputError
from bondlab.io.timestamps import format_timestamps
from bondlab.synth.scene import (
    WaveSpec,
    front_positions_m,
    particle_bubbles,
    render_wave_frame,
    truth_lines_px,
)

__all__ = ["MemorySequence", "choose_dropped_frames", "render_frames", "render_sequence",
           "write_frame"]


def choose_dropped_frames(spec: WaveSpec) -> list[int]:
    """Frame numbers the camera drops: ``round(drop_fraction · n)`` of them, in runs.

    Runs of 1 to ``drop_run_max`` frames are placed at seeded random places, separated by
    at least one kept frame; frames 1 and ``n_frames`` are always kept.

    Examples
    --------
    >>> choose_dropped_frames(WaveSpec(n_frames=50, drop_fraction=0.1, seed=3))
    [6, 7, 8, 13, 40]
    """
    n = spec.n_frames
    target = round(spec.drop_fraction * n)
    rng = np.random.default_rng([spec.seed, 0])
    dropped: set[int] = set()
    attempts = 0
    while len(dropped) < target and attempts < 100 * n:
        attempts += 1
        run = int(rng.integers(1, spec.drop_run_max + 1))
        run = min(run, target - len(dropped))
        start = int(rng.integers(2, n))
        frames = set(range(start, start + run))
        neighbours = {start - 1, start + run}
        if max(frames) >= n or frames & dropped or neighbours & dropped:
            continue
        dropped |= frames
    return sorted(dropped)


def write_frame(path: Path, image: np.ndarray) -> None:
    """Write one frame (TIFF with tifffile, others with OpenCV), via a temporary name."""
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
    if path.suffix.lower() in (".tif", ".tiff"):
        tifffile.imwrite(tmp, image, photometric="minisblack")
    else:
        params = [cv2.IMWRITE_JPEG_QUALITY, 95] if path.suffix.lower() == ".jpg" else []
        if not cv2.imwrite(str(tmp), image, params):
            raise InputError(str(path), "image", "a format OpenCV can write")
    os.replace(tmp, path)


def _jsonable_spec(spec: WaveSpec) -> dict:
    out = {}
    for f in fields(spec):
        value = getattr(spec, f.name)
        if callable(value) or (isinstance(value, tuple) and value and isinstance(
            value[0], np.ndarray
        )):
            value = repr(value) if callable(value) else "array profile"
        out[f.name] = value
    if not spec.relax_rel:  # steady from t = 0: the record of earlier versions
        del out["relax_rel"], out["relax_tau_s"]
    return out


class MemorySequence:
    """A rendered recording held in memory, read like :class:`bondlab.io.Sequence` by
    :func:`bondlab.vision.track_fronts` (``len``, indexing, ``times_s``,
    ``frame_numbers``, ``dropped_frames``, ``frame_interval_s``, ``px_per_mm_x/y``).

    Attributes
    ----------
    frames : list of ndarray
        The kept frames, in order.
    times_s : ndarray
        Recorded timestamps (true time + jitter).
    frame_numbers : ndarray
        Camera numbers of the kept frames.
    dropped_frames : list of int
    px_per_mm_x, px_per_mm_y : float
        Pixels per mm (``px_mm_x``/``px_mm_y``: their deprecated names, one release).
    source : str
    """

    def __init__(self, frames, frame_numbers, times_s, dropped_frames, px_per_mm_x,
                 px_per_mm_y, source="memory"):
        self.frames = list(frames)
        self.frame_numbers = np.asarray(frame_numbers, dtype=np.int64)
        self.times_s = np.asarray(times_s, dtype=np.float64)
        self.dropped_frames = list(dropped_frames)
        self.px_per_mm_x, self.px_per_mm_y = float(px_per_mm_x), float(px_per_mm_y)
        self.source = source

    @property
    def px_mm_x(self) -> float:
        """Deprecated name of ``px_per_mm_x``, for one release."""
        return self.px_per_mm_x

    @property
    def px_mm_y(self) -> float:
        """Deprecated name of ``px_per_mm_y``, for one release."""
        return self.px_per_mm_y

    def __len__(self) -> int:
        return len(self.frames)

    def __getitem__(self, k):
        return self.frames[k]

    @property
    def frame_interval_s(self) -> float | None:
        """Median timestamp interval per camera frame (None with fewer than 2 frames)."""
        if self.times_s.size < 2:
            return None
        return float(np.median(np.diff(self.times_s) / np.diff(self.frame_numbers)))


def render_frames(spec: WaveSpec) -> tuple[MemorySequence, dict]:
    """Render a recording in memory: the kept frames and the ground truth.

    The same frames, timestamps and truth as :func:`render_sequence` (which writes them),
    without the files; ``truth`` lacks only the ``spec`` record.

    Parameters
    ----------
    spec : WaveSpec

    Returns
    -------
    (MemorySequence, dict)

    Examples
    --------
    >>> seq, truth = render_frames(WaveSpec(shape=(32, 64), n_frames=10, drop_fraction=0.2))
    >>> len(seq), truth["dropped_frames"], seq.frame_numbers.tolist()
    (8, [7, 8], [1, 2, 3, 4, 5, 6, 9, 10])
    """
    spec.validate()
    dropped = choose_dropped_frames(spec)
    kept = [n for n in range(1, spec.n_frames + 1) if n not in set(dropped)]
    rng_time = np.random.default_rng([spec.seed, 3])
    t_true = {n: (n - 1) / spec.fps for n in range(1, spec.n_frames + 1)}
    jitter = rng_time.normal(0.0, spec.jitter_s, spec.n_frames) if spec.jitter_s > 0 else (
        np.zeros(spec.n_frames)
    )
    t_recorded = {n: t_true[n] + float(jitter[n - 1]) for n in t_true}
    bubbles = particle_bubbles(spec)
    lines = truth_lines_px(spec)
    images, frames = [], []
    for n in kept:
        images.append(render_wave_frame(
            spec, t_true[n], rng=np.random.default_rng([spec.seed, 4, n]), bubbles=bubbles
        ))
        x_m = front_positions_m(spec, t_true[n], lines)
        frames.append({
            "frame": n,
            "t_true_s": t_true[n],
            "t_recorded_s": t_recorded[n],
            "front_x_m": x_m.tolist(),
            "front_x_px": (x_m * spec.px_per_m_x).tolist(),
        })
    top, bottom = spec.beam_edges
    truth = {
        "name": spec.name,
        "n_frames": spec.n_frames,
        "frame_numbers": kept,
        "dropped_frames": dropped,
        "fps": spec.fps,
        "velocity_m_s": spec.velocity_m_s,
        "stop_x_m": spec.stop_x_m,
        "px_per_mm_x": spec.px_per_mm_x,
        "px_per_mm_y": spec.px_per_m_y / 1e3,
        "px_mm_x": spec.px_per_mm_x,  # the names before px_per_mm_x, for one release
        "px_mm_y": spec.px_per_m_y / 1e3,
        "beam_edges_px": [top, bottom],
        "beam_edges_m": [top / spec.px_per_m_y, bottom / spec.px_per_m_y],
        "lines_px": lines,
        "lines_m": [r / spec.px_per_m_y for r in lines],
        "bubbles": [list(b) for b in bubbles],
        "frames": frames,
    }
    seq = MemorySequence(images, kept, [t_recorded[n] for n in kept], dropped,
                         spec.px_per_mm_x, spec.px_per_m_y / 1e3, source=f"memory:{spec.name}")
    return seq, truth


def render_sequence(spec: WaveSpec, folder: str | Path) -> dict:
    """Render a bonding-wave recording into ``folder`` and return its ground truth.

    Parameters
    ----------
    spec : WaveSpec
        The scene, camera and recording defects.
    folder : str or Path
        Output folder (created; earlier frames of the same name are removed first).

    Returns
    -------
    dict
        The content written to ``truth.json``.

    Examples
    --------
    >>> import tempfile
    >>> truth = render_sequence(WaveSpec(shape=(32, 64), n_frames=6), tempfile.mkdtemp())
    >>> truth["frame_numbers"], truth["velocity_m_s"]
    ([1, 2, 3, 4, 5, 6], 0.02)
    """
    spec.validate()
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    pattern = re.compile(re.escape(spec.name) + r"\d{6,}\.(tif|tiff|png|bmp|jpg)$")
    for old in folder.iterdir():
        if pattern.match(old.name):
            old.unlink()
    seq, truth = render_frames(spec)
    for n, image in zip(seq.frame_numbers, seq.frames, strict=True):
        write_frame(folder / f"{spec.name}{int(n):06d}.{spec.ext}", image)
    stamps = format_timestamps(
        [int(n) for n in seq.frame_numbers], seq.times_s.tolist(),
        layout=spec.timestamp_layout, separator=spec.separator,
        decimal_comma=spec.decimal_comma, name=spec.name, ext=spec.ext,
        clock_start_s=spec.clock_start_s,
        header="frame\tclock" if spec.timestamp_layout.endswith("clock") else "frame\ttime_s",
    )
    _write_text(folder / f"{spec.name}.txt", stamps)
    truth["spec"] = _jsonable_spec(spec)
    _write_text(folder / "truth.json", json.dumps(truth, indent=1, allow_nan=False) + "\n")
    return truth


def _write_text(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)
