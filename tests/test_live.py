"""Live tracking (``bondlab track --watch``): a writer thread replays the fixtures into a
folder the way a camera does, and the live run must end with the offline results.

The idle times (1 s) are long against the writer's pauses (under 0.1 s), so a loaded
machine does not end a live pass before the recording does."""

import json
import os
import shutil
import threading
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import tifffile
from typer.testing import CliRunner

from bondlab.cli import app
from bondlab.io.sequence import _FRAME_NAME
from bondlab.io.watch import FolderWatch, RecordingRestarted
from bondlab.live import LiveTracker, follow

FIXTURES = Path(__file__).resolve().parent.parent / "fixtures"
runner = CliRunner()


def _stamp_lines(folder: Path, name: str) -> tuple[list[str], dict[int, str]]:
    """Header/comment lines and the data line of every frame number."""
    head, lines = [], {}
    for k, text in enumerate((folder / f"{name}.txt").read_text().splitlines(True)):
        first = text.split("#", 1)[0].strip()
        if not first:
            head.append(text)
            continue
        number = int(first.replace(";", " ").replace("\t", " ").split()[0])
        lines[number] = text
        assert k > 0 or not head
    return head, lines


class CameraReplay(threading.Thread):
    """Replay a fixture folder into ``target`` at ``fps``: each image in ``chunks``
    pieces with pauses (up to 3 polls: a half-written file is stable for a while), the
    timestamp line before the image for even frames and after it for odd ones."""

    def __init__(self, source: Path, target: Path, fps: float, *, chunks: int = 4,
                 seed: int = 0, start_delay_s: float = 0.1):
        super().__init__(daemon=True)
        self.source, self.target, self.fps = source, target, fps
        self.chunks, self.rng = chunks, np.random.default_rng(seed)
        self.start_delay_s = start_delay_s
        self.error = None

    def run(self):
        try:
            self._replay()
        except Exception as exc:  # pragma: no cover - reported by the test
            self.error = exc

    def _replay(self):
        files = sorted(p for p in self.source.iterdir() if _FRAME_NAME.match(p.name))
        name = _FRAME_NAME.match(files[0].name)["name"]
        head, lines = _stamp_lines(self.source, name)
        self.target.mkdir(parents=True, exist_ok=True)
        time.sleep(self.start_delay_s)
        stamps = open(self.target / f"{name}.txt", "w")
        stamps.writelines(head)
        stamps.flush()
        period = 1.0 / self.fps
        t0 = time.monotonic()
        for k, path in enumerate(files):
            number = int(_FRAME_NAME.match(path.name)["number"])
            wait = t0 + k * period - time.monotonic()
            if wait > 0:
                time.sleep(wait)
            before = number % 2 == 0
            if before:
                stamps.write(lines[number])
                stamps.flush()
            data = path.read_bytes()
            cuts = np.sort(self.rng.integers(1, len(data), self.chunks - 1))
            with open(self.target / path.name, "wb") as out:
                for a, b in zip(np.r_[0, cuts], np.r_[cuts, len(data)], strict=True):
                    out.write(data[a:b])
                    out.flush()
                    time.sleep(float(self.rng.uniform(0.0, min(0.06, 0.3 * period))))
            if not before:
                stamps.write(lines[number])
                stamps.flush()
        stamps.close()


def _mm_per_px(fixture: str) -> str:
    truth = json.loads((FIXTURES / fixture / "truth.json").read_text())
    return repr(1.0 / truth["spec"]["px_per_mm_x"])


def _offline(folder: Path, out: Path, mm_per_px: str):
    res = runner.invoke(app, ["track", str(folder), "--mm-per-px", mm_per_px, "--json",
                              "--out", str(out)])
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout)


@pytest.mark.parametrize("fixture", ["wave_tif16", "wave_png8"])
@pytest.mark.parametrize("fps", [12.0, 100.0])
def test_live_equals_offline(tmp_path, fixture, fps):
    folder = tmp_path / "rec"
    writer = CameraReplay(FIXTURES / fixture, folder, fps, seed=int(fps))
    writer.start()
    res = runner.invoke(app, ["track", str(folder), "--watch", "--mm-per-px", _mm_per_px(fixture),
                              "--json", "--idle", "1.0", "--every", "4",
                              "--out", str(tmp_path / "live")])
    writer.join(timeout=30)
    assert writer.error is None
    assert res.exit_code == 0, res.output
    live = json.loads(res.stdout)
    offline = _offline(folder, tmp_path / "offline", _mm_per_px(fixture))
    files = {Path(f).name for f in live.pop("files")}
    offline.pop("files")
    assert live == offline  # identical velocities, lines, statuses, metadata
    assert files == {"fronts.csv", "fronts.parquet", "contours.csv", "contours.parquet",
                     "chronograph.png", "velocity.png"}
    for name in ("fronts.parquet", "contours.parquet"):
        pd.testing.assert_frame_equal(pd.read_parquet(tmp_path / "live" / name),
                                      pd.read_parquet(tmp_path / "offline" / name),
                                      check_exact=True)
    truth = json.loads((FIXTURES / fixture / "truth.json").read_text())
    assert live["dropped_frames"] == truth["dropped_frames"]
    assert live["velocity_m_s"] == pytest.approx(truth["velocity_m_s"], rel=0.01)


@pytest.mark.parametrize("fixture", ["wave_tif16", "wave_png8"])
def test_watch_returns_only_complete_frames(tmp_path, fixture):
    """Every frame the watch hands over is the finished file, with the offline time."""
    folder = tmp_path / "rec"
    writer = CameraReplay(FIXTURES / fixture, folder, 60.0, chunks=6, seed=3)
    writer.start()
    watch = FolderWatch(folder, idle_s=1.0, poll_s=0.01)
    got = [(f.number, f.time_s, f.image.copy()) for f in watch.frames()]
    writer.join(timeout=30)
    from bondlab.io import open_sequence

    seq = open_sequence(FIXTURES / fixture)
    assert [n for n, _, _ in got] == seq.frame_numbers.tolist()
    times = np.array([t for _, t, _ in got])
    np.testing.assert_array_equal(times - times[0], seq.times_s)
    for (number, _, image), frame in zip(got, seq, strict=True):
        assert np.array_equal(image, frame), number
    dropped = [n for e in watch.events if e.kind == "dropped" for n in e.frames]
    assert dropped == seq.dropped_frames


def _frame(folder: Path, n: int, value: int = 0):
    tifffile.imwrite(folder / f"ir{n:06d}.tif", np.full((8, 12), 100 * n + value, np.uint16))


def test_missing_line_is_skipped_and_late_line_awaited(tmp_path):
    for n in (1, 2, 3, 4):
        _frame(tmp_path, n)
    (tmp_path / "ir.txt").write_text("1 0.0\n2 0.1\n4 0.3\n")  # no line for frame 3
    watch = FolderWatch(tmp_path, idle_s=1.0, poll_s=0.01)
    gen = watch.frames()
    assert [next(gen).number for _ in range(3)] == [1, 2, 4]
    assert [(e.kind, e.frames) for e in watch.events] == [("missing_line", (3,))]
    _frame(tmp_path, 5)  # its line is not written yet: the watch waits for it

    def late_line():
        with (tmp_path / "ir.txt").open("a") as stamps:
            stamps.write("5 0.4\n")

    threading.Timer(0.1, late_line).start()
    rest = [(f.number, f.time_s) for f in gen]
    assert rest == [(5, 0.4)]


def test_fps_and_seconds_only_layouts(tmp_path):
    for n in (1, 2, 4):
        _frame(tmp_path, n)
    assert [(f.number, f.time_s) for f in FolderWatch(tmp_path, fps=10.0, idle_s=0.1,
                                                      poll_s=0.01).frames()] == [
        (1, 0.0), (2, 0.1), (4, pytest.approx(0.3))]
    (tmp_path / "ir.txt").write_text("0.5\n0.7\n0.9\n")  # seconds only: in file order
    assert [(f.number, f.time_s) for f in FolderWatch(tmp_path, idle_s=0.1,
                                                      poll_s=0.01).frames()] == [
        (1, 0.5), (2, 0.7), (4, 0.9)]


def test_restart_of_the_numbering_stops_with_one_line(tmp_path):
    for n in (1, 2, 3):
        _frame(tmp_path, n)
    (tmp_path / "ir.txt").write_text("1 0.0\n2 0.1\n3 0.2\n")
    watch = FolderWatch(tmp_path, idle_s=1.0, poll_s=0.01)
    gen = watch.frames()
    assert [next(gen).number for _ in range(3)] == [1, 2, 3]
    time.sleep(0.02)
    _frame(tmp_path, 1, value=7)  # a new recording overwrites frame 1
    with pytest.raises(RecordingRestarted, match="frame numbering.*ir000001.tif was "
                       "rewritten after frame 3"):
        next(gen)
    # through the CLI: one error line, exit 2, nothing left in --out
    folder = tmp_path / "cli"
    folder.mkdir()
    for n in (1, 2, 3):
        _frame(folder, n)
    (folder / "ir.txt").write_text("1 0.0\n2 0.1\n3 0.2\n")

    def restart():
        time.sleep(0.4)
        (folder / "ir.txt").write_text("1 5.0\n")

    threading.Thread(target=restart, daemon=True).start()
    res = runner.invoke(app, ["track", str(folder), "--watch", "--mm-per-px", "0.1", "--idle",
                              "2", "--out", str(tmp_path / "out")])
    assert res.exit_code == 2
    lines = res.stderr.strip().splitlines()
    assert lines[-1].startswith("error: ") and "ir.txt shrank" in lines[-1], res.stderr
    assert not (tmp_path / "out").exists()


def test_interrupt_stops_the_live_pass(tmp_path):
    shutil.copytree(FIXTURES / "wave_tif16", tmp_path / "rec")
    tracker = LiveTracker(10.0)
    seen = []

    def on_frame(arrived):
        seen.append(arrived.number)
        if len(seen) == 6:
            raise KeyboardInterrupt

    run = follow(tmp_path / "rec", tracker, idle_s=0.3, poll_s=0.01, every=2,
                 out_dir=tmp_path, on_frame=on_frame)
    assert run.stopped_by == "interrupt" and run.frames == 5 and len(tracker) == 5
    fronts = pd.read_parquet(tmp_path / "fronts.parquet")
    written = sorted(set(fronts["frame"]))
    # refreshed at frame 2, and at frame 4 unless the first refresh took over a fifth of
    # the time between them
    assert (written, run.refreshed) in (([1, 2], 1), ([1, 2, 3, 4], 2))
    assert len(fronts) == 3 * len(written)
    assert (tmp_path / "chronograph.png").stat().st_size > 0


def test_live_fronts_follow_the_offline_tracker(tmp_path):
    """The live per-frame positions are the offline tracker's (live lines come from the
    first frame; offline, the last frame also places them and corrects their shading),
    and the live velocity is the fixture's."""
    from bondlab.io import open_sequence
    from bondlab.vision.track import track_fronts

    shutil.copytree(FIXTURES / "wave_tif16", tmp_path / "rec")
    tracker = LiveTracker(10.0)
    run = follow(tmp_path / "rec", tracker, idle_s=0.2, poll_s=0.01)
    from bondlab.vision.track import STATUSES

    assert run.frames == 22 and "mm/s" in run.last_line
    assert run.last_line.split()[-1] in STATUSES
    offline = track_fronts(open_sequence(tmp_path / "rec", px_per_mm=10.0)).fronts.dropna()
    both = offline.merge(tracker.fronts.dropna(), on=["frame", "line"])
    assert len(both) >= 0.9 * len(offline) and len(offline) >= 30
    diff = np.abs(both["x_m_x"] - both["x_m_y"])
    assert float(np.median(diff)) < 0.05e-4  # 0.05 px
    assert float(np.mean(diff < 0.5e-4)) >= 0.9  # a bubble may fool one frame's line
    truth = json.loads((FIXTURES / "wave_tif16" / "truth.json").read_text())
    assert tracker.velocity().velocity_m_s == pytest.approx(truth["velocity_m_s"], rel=0.01)


def test_watch_needs_a_folder(tmp_path):
    tifffile.imwrite(tmp_path / "stack.tif", np.zeros((3, 4, 4), np.uint16))
    res = runner.invoke(app, ["track", str(tmp_path / "stack.tif"), "--watch", "--mm-per-px",
                              "0.1", "--fps", "10"])
    assert res.exit_code == 2 and "stack.tif: SEQ" in res.stderr
    res = runner.invoke(app, ["track", str(tmp_path / "empty"), "--watch", "--mm-per-px", "0.1",
                              "--idle", "0.2"])
    assert res.exit_code == 2 and "error: " in res.stderr  # nothing arrived: no frames


def test_half_written_jpeg_is_not_taken(tmp_path):
    """A truncated JPEG decodes (grey below the cut): the watch waits for its end marker,
    even when the half file stays unchanged over many polls."""
    import cv2

    y, x = np.mgrid[0:48, 0:64]
    cv2.imwrite(str(tmp_path / "full.jpg"), ((x * 4 + y) % 256).astype(np.uint8))
    data = (tmp_path / "full.jpg").read_bytes()
    folder = tmp_path / "rec"
    folder.mkdir()
    (folder / "ir000001.jpg").write_bytes(data[: len(data) // 2])
    (folder / "ir.txt").write_text("1 0.0\n")
    threading.Timer(0.3, lambda: (folder / "ir000001.jpg").write_bytes(data)).start()
    frames = list(FolderWatch(folder, idle_s=1.0, poll_s=0.01).frames())
    assert len(frames) == 1
    np.testing.assert_array_equal(frames[0].image,
                                  cv2.imread(str(tmp_path / "full.jpg"), cv2.IMREAD_UNCHANGED))


def test_frame_completed_between_look_and_decode_is_not_a_restart(tmp_path, monkeypatch):
    """The camera finishes a half-written frame after the poll's look at it and before its
    decode: the frame is taken from its new state, not reported as a rewritten recording."""
    import cv2

    y, x = np.mgrid[0:48, 0:64]
    cv2.imwrite(str(tmp_path / "full.jpg"), ((x * 4 + y) % 256).astype(np.uint8))
    data = (tmp_path / "full.jpg").read_bytes()
    folder = tmp_path / "rec"
    folder.mkdir()
    frame = folder / "ir000001.jpg"
    frame.write_bytes(data[: len(data) // 2])
    (folder / "ir.txt").write_text("1 0.0\n")
    decode = FolderWatch._decode
    calls = []

    def camera_finishes_first(self, path):
        calls.append(path)
        if len(calls) == 2:  # the second look: the half file was seen unchanged once
            frame.write_bytes(data)
            os.utime(frame, ns=(time.time_ns() + 10**9,) * 2)
        return decode(self, path)

    monkeypatch.setattr(FolderWatch, "_decode", camera_finishes_first)
    frames = list(FolderWatch(folder, idle_s=0.3, poll_s=0.01).frames())
    assert len(frames) == 1 and len(calls) >= 3
    np.testing.assert_array_equal(frames[0].image,
                                  cv2.imread(str(tmp_path / "full.jpg"), cv2.IMREAD_UNCHANGED))


def test_timestamp_file_rewritten_whole_is_followed(tmp_path):
    """Some camera programs rewrite the whole timestamp file for every frame: emptied,
    then the same lines plus a new one. That is followed; a changed first line is a new
    recording."""
    for n in (1, 2):
        _frame(tmp_path, n)
    stamps = tmp_path / "ir.txt"
    stamps.write_text("1 0.0\n")
    watch = FolderWatch(tmp_path, idle_s=1.0, poll_s=0.01)
    gen = watch.frames()
    assert next(gen).number == 1
    stamps.write_text("")  # the program empties the file ...
    watch._poll()          # ... and the watch looks in between
    stamps.write_text("1 0.0\n2 0.1\n")
    second = next(gen)
    assert (second.number, second.time_s) == (2, 0.1)
    stamps.write_text("1 7.0\n2 7.1\n3 7.2\n")  # a new recording's first line
    with pytest.raises(RecordingRestarted, match="ir.txt was rewritten"):
        next(gen)
