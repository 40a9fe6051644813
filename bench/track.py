"""Front-tracking throughput and accuracy on full-size IR frames (2448 × 2058, 16-bit).

Frames are rendered once by :mod:`bondlab.synth` (supersample 1, 2 % noise, vignetting,
beam rows 800–1300 at 12.24 px/mm, 20 mm/s at 12 fps) and held in memory, so the rows
time the tracker, not the disk. Baselines measured in the same run:

* ``np.mean`` of the 3 line bands (15 rows each) of every frame — the least any line
  tracker must do;
* reading one frame back from a TIFF file (page cache), as :func:`bondlab.io.open_sequence`
  does — what a real run costs per frame anyway.

Accuracy per method: RMS of (tracked − true contact line) over frames and lines after
removing each line's constant offset, and the velocity error against the truth.

Run (one core)::

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 \\
        .venv/bin/python bench/track.py [--frames 24] [--repeats 5]
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import tempfile
import time
from pathlib import Path

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402
import tifffile  # noqa: E402

from bondlab.synth import WaveSpec, front_positions_m, render_wave_frame  # noqa: E402
from bondlab.vision import front_contour, front_velocity, track_fronts  # noqa: E402

SPEC = WaveSpec(shape=(2058, 2448), px_mm_x=12.24, beam_edges_px=(800, 1300),
                velocity_m_s=0.02, x0_m=20e-3, fps=12.0, supersample=1, noise_rel=0.02,
                bit_depth=16, seed=7)


class MemorySequence:
    """Frames held in memory, with the attributes :func:`track_fronts` reads."""

    def __init__(self, frames, times_s, px_mm):
        self.frames = frames
        self.times_s = np.asarray(times_s, dtype=float)
        self.frame_numbers = np.arange(1, len(frames) + 1)
        self.px_mm_x = self.px_mm_y = px_mm
        self.dropped_frames = []
        self.frame_interval_s = float(np.median(np.diff(self.times_s)))
        self.source = "memory"

    def __len__(self):
        return len(self.frames)

    def __getitem__(self, k):
        return self.frames[k]


def median_time(func, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        func()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def accuracy(seq, method, contour=False):
    tracked = track_fronts(seq, method=method, contour=contour)
    res = front_velocity(tracked)
    errs = []
    for line in tracked.lines.itertuples():
        d = tracked.fronts[(tracked.fronts["line"] == line.line)]
        e = []
        for k, x_m in enumerate(d["x_m"].to_numpy()):
            if np.isfinite(x_m):
                truth = front_positions_m(SPEC, seq.times_s[k], [line.row])[0]
                e.append((x_m - truth) * SPEC.px_per_m_x)
        e = np.array(e)
        errs.append(e - e.mean())
    rms = float(np.sqrt(np.mean(np.concatenate(errs) ** 2)))
    v_err = (res.velocity_m_s / SPEC.velocity_m_s - 1.0) * 100.0
    return rms, v_err, tracked


def contour_accuracy(tracked, seq):
    errs = []
    top, bottom = SPEC.beam_edges
    for k, (_frame, grp) in enumerate(tracked.contours.groupby("frame")):
        rows = np.rint(grp["y_m"].to_numpy() * SPEC.px_per_m_y).astype(int)
        inner = (rows >= top + 4) & (rows < bottom - 4)
        truth = front_positions_m(SPEC, seq.times_s[k], rows[inner]) * SPEC.px_per_m_x
        e = grp["x_m"].to_numpy()[inner] * SPEC.px_per_m_x - truth
        errs.append(e[np.isfinite(e)])
    e = np.concatenate(errs)
    return float(np.sqrt(np.mean((e - e.mean()) ** 2)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=24)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--out", type=Path, default=None, help="Markdown table to write.")
    args = parser.parse_args()

    t0 = time.perf_counter()
    times = np.arange(args.frames) / SPEC.fps
    frames = [render_wave_frame(SPEC, t, rng=np.random.default_rng([7, k]))
              for k, t in enumerate(times)]
    render_s = time.perf_counter() - t0
    seq = MemorySequence(frames, times, SPEC.px_mm_x)
    n = len(frames)
    rows = [(1000 - 7, 1000 + 8), (1050 - 7, 1050 + 8), (1175 - 7, 1175 + 8)]

    def bare_mean():
        for f in frames:
            for r0, r1 in rows:
                f[r0:r1].mean(axis=0, dtype=np.float64)

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "frame000001.tif"
        tifffile.imwrite(path, frames[0], photometric="minisblack")
        tifffile.imread(path)

        def read_frames():
            for _ in range(n):
                tifffile.imread(path)

        t_read = median_time(read_frames, args.repeats)
    t_mean = median_time(bare_mean, args.repeats)
    results = []
    for method in ("peak", "erf"):
        t = median_time(lambda m=method: track_fronts(seq, method=m), args.repeats)
        rms, v_err, _ = accuracy(seq, method)
        results.append((f"track_fronts, 3 lines, method={method}", t, rms, v_err))
    t = median_time(lambda: track_fronts(seq, contour=True), args.repeats)
    rms, v_err, tracked = accuracy(seq, "peak", contour=True)
    c_rms = contour_accuracy(tracked, seq)
    results.append(("track_fronts, 3 lines + contour (500 beam rows)", t, rms, v_err))
    t_full = median_time(lambda: [front_contour(f) for f in frames], max(1, args.repeats // 2))
    t_beam = median_time(lambda: [front_contour(f, rows=SPEC.beam_edges) for f in frames],
                         max(1, args.repeats // 2))

    def fps(seconds):
        return n / seconds

    lines = [
        "# Front tracking benchmark (`bench/track.py`)",
        "",
        f"Command: `OMP_NUM_THREADS=1 .venv/bin/python bench/track.py --frames {args.frames} "
        f"--repeats {args.repeats}`",
        f"Machine: {platform.machine()} {platform.processor() or ''} "
        f"{os.cpu_count()}-core VM (one core used), Python {platform.python_version()}, "
        f"numpy {np.__version__}.",
        f"Frames: {n} synthetic 2448 × 2058 uint16 frames in memory (rendered in "
        f"{render_s:.0f} s), beam rows 800–1300, 20 mm/s at 12 fps, 2 % noise. "
        f"Times are the median of {args.repeats} runs over all frames.",
        "",
        "| what | frames/s | time / bare mean | time / TIFF read | position RMS (px) "
        "| velocity error |",
        "|---|---:|---:|---:|---:|---:|",
        f"| baseline: bare `np.mean` of 3 line bands | {fps(t_mean):.0f} | 1 | "
        f"{t_mean / t_read:.3f} | – | – |",
        f"| baseline: read one frame from TIFF (page cache) | {fps(t_read):.0f} | "
        f"{t_read / t_mean:.1f} | 1 | – | – |",
    ]
    for name, t, rms, v_err in results:
        lines.append(f"| {name} | {fps(t):.0f} | {t / t_mean:.0f} | {t / t_read:.2f} | "
                     f"{rms:.3f} | {v_err:+.3f} % |")
    lines.append(f"| `front_contour` on whole frames (2058 rows, no prior) | {fps(t_full):.1f} "
                 f"| {t_full / t_mean:.0f} | {t_full / t_read:.1f} | {c_rms:.3f} (contour "
                 "rows, with prior) | – |")
    lines.append(f"| `front_contour` on the beam rows (500 rows, no prior) | {fps(t_beam):.1f} "
                 f"| {t_beam / t_mean:.0f} | {t_beam / t_read:.1f} | – | – |")
    lines += [
        "",
        "Position RMS: tracked − true contact line after removing each line's constant",
        "offset (the intensity edge lies ahead of the contact line); velocity error against",
        "the rendered 20 mm/s. `time / X` = the row's time over the baseline's, same run",
        "(the bare mean is the least any line tracker does; the TIFF read is what a real",
        "run pays per frame anyway). Rows with `track_fronts` include the per-sequence",
        "set-up (beam edges and strips on the first and last frames).",
    ]
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out is not None:
        tmp = args.out.with_name(f".{args.out.name}.tmp")
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, args.out)


if __name__ == "__main__":
    main()
