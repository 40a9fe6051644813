"""Read throughput of :class:`bondlab.io.Sequence` against a bare ``tifffile.imread`` loop.

Full-size camera frames (2448 × 2058, uint16, uncompressed TIFF, 10 MB each) in a temporary
lab folder with a timestamp file. Each run reads every frame once; the table gives the
median over runs (frames in the OS page cache after the first write, so this measures
the reader's own overhead, not the disk). Ratio = Sequence throughput / bare throughput
(target ≥ 0.9). The bare loop binds each frame to a name until the next read, as any
consumer of an iterator does; a second bare loop that frees each frame before the next
read is shown too (glibc then reuses one buffer and skips page faults: a lower bound).

Usage::

    .venv/bin/python bench/io.py [--frames 60] [--runs 5]
"""

from __future__ import annotations

import argparse
import platform
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
import tifffile

from bondlab.io import open_sequence

SHAPE = (2058, 2448)  # rows, cols: 2448 × 2058 px camera


def _write(folder: Path, n_frames: int) -> list[Path]:
    rng = np.random.default_rng(0)
    base = rng.integers(0, 4096, size=SHAPE, dtype=np.uint16)
    paths = []
    for n in range(1, n_frames + 1):
        path = folder / f"ir{n:06d}.tif"
        tifffile.imwrite(path, base + np.uint16(n), photometric="minisblack")
        paths.append(path)
    (folder / "ir.txt").write_text("".join(f"{n}\t{(n - 1) / 12:.6f}\n"
                                           for n in range(1, n_frames + 1)))
    return paths


def _bare(paths: list[Path]) -> float:
    """The loop a user writes: each frame stays bound until the next one is read."""
    start = time.perf_counter()
    total = 0
    for path in paths:
        frame = tifffile.imread(path)
        total += int(frame[0, 0])
    return time.perf_counter() - start


def _bare_dropped(paths: list[Path]) -> float:
    """Each frame freed before the next read (allocator reuses one buffer: a lower bound)."""
    start = time.perf_counter()
    total = 0
    for path in paths:
        total += int(tifffile.imread(path)[0, 0])
    return time.perf_counter() - start


def _sequence(folder: Path) -> float:
    start = time.perf_counter()
    total = 0
    for frame in open_sequence(folder):
        total += int(frame[0, 0])
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--frames", type=int, default=60)
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        paths = _write(folder, args.frames)
        _bare(paths), _sequence(folder)  # warm the page cache and imports
        bare, dropped, seq = [], [], []
        for _ in range(args.runs):  # interleaved, so drifts hit all alike
            bare.append(_bare(paths))
            dropped.append(_bare_dropped(paths))
            seq.append(_sequence(folder))
    mb = args.frames * SHAPE[0] * SHAPE[1] * 2 / 1e6
    t_bare, t_seq = statistics.median(bare), statistics.median(seq)
    t_dropped = statistics.median(dropped)
    print(f"machine: {platform.machine()} {platform.processor() or ''}".strip())
    print(f"frames: {args.frames} x {SHAPE[1]}x{SHAPE[0]} uint16 ({mb:.0f} MB), "
          f"runs: {args.runs}")
    print("| reader | median s | frames/s | MB/s |")
    print("|---|---|---|---|")
    rows = (
        ("tifffile.imread loop (frame = imread(p))", t_bare),
        ("tifffile.imread loop, frame freed at once", t_dropped),
        ("bondlab Sequence (for frame in seq), incl. open", t_seq),
    )
    for name, t in rows:
        print(f"| {name} | {t:.3f} | {args.frames / t:.1f} | {mb / t:.0f} |")
    print(f"ratio (Sequence / bare loop throughput): {t_bare / t_seq:.3f}")
    print(f"ratio (Sequence / frame-freed loop throughput): {t_dropped / t_seq:.3f}")


if __name__ == "__main__":
    main()
