"""Read throughput of every :class:`bondlab.io.Sequence` reader against the bare library
loop that does the same work, in the same run.

* **folder**: full-size camera frames (2448 × 2058, uint16, uncompressed TIFF, 10 MB
  each) in a lab folder with a timestamp file, against ``tifffile.imread`` per file. The
  bare loop binds each frame to a name until the next read, as any consumer of an
  iterator does; a second bare loop that frees each frame before the next read is shown
  too (glibc then reuses one buffer and skips page faults: a lower bound);
* **stack**: a multi-page uncompressed TIFF of high-speed camera frames (640 × 512,
  uint16), against ``for page in TiffFile(path).pages: page.asarray()`` (one open file);
* **video (PyAV)**: the same frames as a lossless FFV1 ``gray16le`` MKV (with the ``video``
  extra), against ``for frame in container.decode(video=0): frame.to_ndarray()``;
  and a random-access pass (frames in a shuffled order: keyframe seeks) against the
  sequential one;
* **video (OpenCV)**: an 8-bit MJPG AVI through the OpenCV fallback reader, against a
  ``cv2.VideoCapture.read()`` loop;
* **frames**: :meth:`Sequence.from_frames` over a list of arrays, against iterating the
  list (the overhead of the Sequence: checks, orientation);
* **live**: ``bondlab track --watch``'s live pass (:func:`bondlab.live.follow`: polling,
  completeness checks, decoding, locating the front on 3 lines, a velocity refit every 25
  frames) over a complete folder of 640 × 512 frames, against the offline
  ``track_fronts`` on the same folder: the rate at which the live pass keeps up.

Each reader is timed over every frame once per run (``open_sequence`` included), runs
interleaved with the bare loop so drifts hit both alike; the table gives medians and the
ratio = Sequence throughput / bare-loop throughput in the same run (target ≥ 0.9; the
random-access row's ratio is against the sequential Sequence pass; for ``from_frames``
the bare loop does nothing but hand over list items, so its row shows the Sequence's
per-frame cost, in µs, more than a ratio). Files are in the OS
page cache after the first pass: this measures the readers' own cost, not the disk.

Usage::

    .venv/bin/python bench/io.py [--frames 60] [--fast-frames 200] [--runs 5]
"""

from __future__ import annotations

import argparse
import fractions
import platform
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
import tifffile

from bondlab.io import Sequence, open_sequence

SHAPE = (2058, 2448)  # rows, cols: 2448 × 2058 px camera
FAST_SHAPE = (512, 640)  # a high-speed SWIR camera (640 × 512)


def _timed(loop) -> float:
    start = time.perf_counter()
    loop()
    return time.perf_counter() - start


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


def _fast_frames(n: int) -> np.ndarray:
    """An IR-like recording: a smooth vignetted field, a front moving along x, and a few
    counts of noise (white noise alone would make a lossless codec the whole cost)."""
    rng = np.random.default_rng(1)
    y, x = np.mgrid[0:FAST_SHAPE[0], 0:FAST_SHAPE[1]]
    field = 6000.0 + 3000.0 * np.exp(-(((x - 320) / 400.0) ** 2 + ((y - 256) / 300.0) ** 2))
    out = np.empty((n, *FAST_SHAPE), np.uint16)
    for k in range(n):
        front = x < (k * 640.0 / max(n, 1))
        image = field * np.where(front, 1.0, 0.6) + rng.normal(0.0, 4.0, FAST_SHAPE)
        out[k] = np.clip(image, 0, 65535).astype(np.uint16)
    return out


# -- the loops ------------------------------------------------------------------------


def _consume(frames) -> int:
    total = 0
    for frame in frames:
        total += int(frame[0, 0])
    return total


def _bare_files(paths):
    total = 0
    for path in paths:
        frame = tifffile.imread(path)
        total += int(frame[0, 0])


def _bare_files_dropped(paths):
    total = 0
    for path in paths:
        total += int(tifffile.imread(path)[0, 0])


def _bare_stack(path):
    with tifffile.TiffFile(path) as tif:
        _consume(page.asarray() for page in tif.pages)


def _bare_pyav(path):
    import av

    with av.open(str(path)) as container:
        _consume(f.to_ndarray() for f in container.decode(video=0))


def _bare_cv2(path):
    import cv2

    capture = cv2.VideoCapture(str(path))
    total = 0
    while True:
        ok, frame = capture.read()
        if not ok:
            break
        total += int(cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY)[0, 0])
    capture.release()


def _sequence(path, **kwargs):
    with open_sequence(path, **kwargs) as seq:
        _consume(seq)


def _random_access(path, order, **kwargs):
    with open_sequence(path, **kwargs) as seq:
        _consume(seq[int(k)] for k in order)


def _opencv_sequence(path):
    from bondlab.io import sequence as sequence_module

    have = sequence_module._have_pyav
    sequence_module._have_pyav = lambda: False  # the fallback reader, as without PyAV
    try:
        _sequence(path, fps=1000.0)
    finally:
        sequence_module._have_pyav = have


IDLE_S = 0.05


def _live(folder):
    from bondlab.live import LiveTracker, follow

    run = follow(folder, LiveTracker(10.0), idle_s=IDLE_S, poll_s=0.005)
    assert run.frames > 0


def _offline(folder):
    from bondlab.vision.track import track_fronts

    with open_sequence(folder, px_per_mm=10.0) as seq:
        track_fronts(seq)


# -- the cases --------------------------------------------------------------------------


def _write_mkv(path: Path, frames: np.ndarray) -> bool:
    try:
        import av
    except ImportError:
        return False
    with av.open(str(path), "w") as container:
        # 1000 frames/s: an MKV clock counts milliseconds, so every frame has its own pts
        stream = container.add_stream("ffv1", rate=fractions.Fraction(1000, 1))
        stream.width, stream.height, stream.pix_fmt = FAST_SHAPE[1], FAST_SHAPE[0], "gray16le"
        stream.codec_context.gop_size = 25
        for image in frames:
            for packet in stream.encode(av.VideoFrame.from_ndarray(image, format="gray16le")):
                container.mux(packet)
        for packet in stream.encode():
            container.mux(packet)
    return True


def _write_avi(path: Path, frames: np.ndarray) -> None:
    import cv2

    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 1000.0,
                             (FAST_SHAPE[1], FAST_SHAPE[0]), isColor=False)
    for image in frames:
        writer.write((image >> 6).astype(np.uint8))
    writer.release()


def _cases(tmp: Path, args) -> list[tuple[str, str, int, float, object, object]]:
    """(reader, bare loop, frames, MB per frame, reader loop, bare loop)."""
    folder = tmp / "folder"
    folder.mkdir()
    paths = _write(folder, args.frames)
    mb_full = SHAPE[0] * SHAPE[1] * 2 / 1e6
    mb_fast = FAST_SHAPE[0] * FAST_SHAPE[1] * 2 / 1e6
    n = args.fast_frames
    frames = _fast_frames(n)
    stack = tmp / "stack.tif"
    tifffile.imwrite(stack, frames, photometric="minisblack")
    fast_folder = tmp / "fast"
    fast_folder.mkdir()
    for k, image in enumerate(frames, start=1):
        tifffile.imwrite(fast_folder / f"ir{k:06d}.tif", image, photometric="minisblack")
    (fast_folder / "ir.txt").write_text("".join(f"{k}\t{(k - 1) / 1700:.7f}\n"
                                                for k in range(1, n + 1)))
    cases = [
        ("folder: Sequence (for frame in seq), incl. open",
         "tifffile.imread loop (frame = imread(p))", args.frames, mb_full,
         lambda: _sequence(folder), lambda: _bare_files(paths)),
        ("folder: Sequence, incl. open", "tifffile.imread loop, frame freed at once",
         args.frames, mb_full, lambda: _sequence(folder), lambda: _bare_files_dropped(paths)),
        ("stack: Sequence, incl. open", "TiffFile(p).pages: page.asarray()", n, mb_fast,
         lambda: _sequence(stack, fps=1700.0), lambda: _bare_stack(stack)),
    ]
    mkv = tmp / "fast.mkv"
    if _write_mkv(mkv, frames):
        rng = np.random.default_rng(2)
        order = rng.permutation(n)[: max(1, n // 4)]  # a quarter of the frames, shuffled
        k = order.size
        cases += [
            ("video (PyAV, FFV1 16-bit MKV, keyframe every 25): Sequence, incl. open",
             "av container.decode(): to_ndarray()", n, mb_fast,
             lambda: _sequence(mkv), lambda: _bare_pyav(mkv)),
            ("video (PyAV): n/4 frames in random order (keyframe seeks)",
             "the same n/4 frames in order", k, mb_fast,
             lambda: _random_access(mkv, order), lambda: _random_access(mkv, np.sort(order))),
        ]
    avi = tmp / "fast.avi"
    _write_avi(avi, frames)
    cases += [
        ("video (OpenCV fallback, MJPG AVI): Sequence, incl. open",
         "cv2.VideoCapture.read() loop", n, mb_fast / 2, lambda: _opencv_sequence(avi),
         lambda: _bare_cv2(avi)),
        ("live: follow() over a complete 640x512 folder (idle 0.05 s excluded)",
         "offline track_fronts on the folder", n, mb_fast,
         lambda: _live(fast_folder), lambda: _offline(fast_folder)),
        ("frames: Sequence.from_frames over a list", "for frame in list", n, mb_fast,
         lambda: _consume(Sequence.from_frames(list(frames), np.arange(n) / 1700.0)),
         lambda: _consume(list(frames))),
    ]
    return cases


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--frames", type=int, default=60, help="full-size folder frames")
    parser.add_argument("--fast-frames", type=int, default=200,
                        help="640 x 512 frames of the stack and video cases")
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, bare_name, n, mb, reader, bare in _cases(Path(tmp), args):
            reader(), bare()  # warm the page cache and imports
            t_reader, t_bare = [], []
            idle = IDLE_S if name.startswith("live") else 0.0
            for _ in range(args.runs):
                t_bare.append(_timed(bare))
                t_reader.append(_timed(reader) - idle)
            rows.append((name, bare_name, n, mb, statistics.median(t_reader),
                         statistics.median(t_bare)))
    print(f"machine: {platform.machine()} {platform.processor() or ''}".strip()
          + f", runs: {args.runs} (median)")
    print("| reader | frames | median s | frames/s | MB/s | bare loop (same run) | "
          "bare frames/s | ratio |")
    print("|---|---|---|---|---|---|---|---|")
    for name, bare_name, n, mb, t, tb in rows:
        print(f"| {name} | {n} | {t:.3f} | {n / t:.0f} | {n * mb / t:.0f} | {bare_name} | "
              f"{n / tb:.0f} | {tb / t:.3f} |")
    _, _, n, _, t, tb = rows[-1]
    print(f"from_frames: {(t - tb) / n * 1e6:.1f} µs per frame over the bare list")


if __name__ == "__main__":
    main()
