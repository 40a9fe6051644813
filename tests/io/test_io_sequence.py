"""Sequence reader: folders, stacks, AVI, ROI/orientation, laziness, bad inputs."""

import json
from pathlib import Path

import cv2
import numpy as np
import pytest
import tifffile

from bondlab.errors import InputError
from bondlab.io import Calibration, open_sequence, read_image
from bondlab.io import sequence as sequence_module
from bondlab.synth import WaveSpec, render_sequence

FIXTURES = Path(__file__).resolve().parents[2] / "fixtures"


def _write_folder(folder, numbers, *, ext="tif", dtype=np.uint16, shape=(6, 9), stamps=True,
                  name="ir"):
    folder.mkdir(parents=True, exist_ok=True)
    for n in numbers:
        image = (np.arange(np.prod(shape)).reshape(shape) + n).astype(dtype)
        path = folder / f"{name}{n:06d}.{ext}"
        if ext in ("tif", "tiff"):
            tifffile.imwrite(path, image)
        else:
            assert cv2.imwrite(str(path), image)
    if stamps:
        lines = "".join(f"{n}\t{(n - 1) * 0.1:.6f}\n" for n in numbers)
        (folder / f"{name}.txt").write_text("# frame\ttime_s\n" + lines)
    return folder


@pytest.mark.parametrize(("ext", "dtype"), [("tif", np.uint16), ("tiff", np.uint8),
                                            ("png", np.uint16), ("png", np.uint8),
                                            ("bmp", np.uint8)])
def test_folder_formats_and_dtypes(tmp_path, ext, dtype):
    folder = _write_folder(tmp_path / "seq", [1, 2, 3, 5, 6], ext=ext, dtype=dtype)
    seq = open_sequence(folder)
    assert len(seq) == 5
    assert seq.frame_numbers.tolist() == [1, 2, 3, 5, 6]
    np.testing.assert_allclose(seq.times_s, [0.0, 0.1, 0.2, 0.4, 0.5], atol=1e-9)
    assert seq.dropped_frames == [4]
    assert seq.shape == (6, 9) and seq.dtype == np.dtype(dtype)
    frames = list(seq)
    assert [int(f[0, 0]) for f in frames] == [1, 2, 3, 5, 6]
    assert int(seq[-1][0, 0]) == 6 and int(seq.frame(5)[0, 0]) == 5
    assert seq.fps == pytest.approx(10.0, rel=1e-9)
    assert seq.duration_s == pytest.approx(0.5, abs=1e-12)


def test_jpg_folder(tmp_path):
    folder = tmp_path / "jpg"
    folder.mkdir()
    for n in (1, 2):
        cv2.imwrite(str(folder / f"cam{n:06d}.jpg"), np.full((8, 8), 100, np.uint8))
    seq = open_sequence(folder, fps=15.0)
    assert seq.dtype == np.uint8 and abs(int(seq[0][4, 4]) - 100) <= 2
    np.testing.assert_allclose(seq.times_s, [0.0, 1 / 15], atol=1e-12)


def test_fixed_fps_keeps_gaps(tmp_path):
    folder = _write_folder(tmp_path / "s", [1, 2, 5], stamps=False)
    seq = open_sequence(folder, fps=10.0)
    np.testing.assert_allclose(seq.times_s, [0.0, 0.1, 0.4], atol=1e-12)
    assert seq.dropped_frames == [3, 4]
    with pytest.raises(InputError, match=r"timestamp file ir\.txt or a fixed fps"):
        open_sequence(folder)


def test_open_by_one_frame_path(tmp_path):
    folder = _write_folder(tmp_path / "s", [1, 2, 3])
    assert len(open_sequence(folder / "ir000002.tif")) == 3


def test_getitem_slices_and_errors(tmp_path):
    seq = open_sequence(_write_folder(tmp_path / "s", [1, 2, 3, 4]))
    sub = seq[1:3]
    assert len(sub) == 2 and sub.frame_numbers.tolist() == [2, 3]
    assert int(sub[0][0, 0]) == 2
    np.testing.assert_allclose(sub.times_s, [0.1, 0.2], atol=1e-12)
    with pytest.raises(IndexError):
        seq[4]
    with pytest.raises(KeyError):
        seq.frame(9)


def test_roi_and_direction(tmp_path):
    folder = _write_folder(tmp_path / "s", [1, 2])
    raw = read_image(folder / "ir000001.tif")
    cases = {
        "+x": raw[1:5, 2:8],
        "-x": raw[1:5, 2:8][:, ::-1],
        "+y": raw[1:5, 2:8].T,
        "-y": raw[1:5, 2:8][::-1].T,
    }
    for direction, expected in cases.items():
        seq = open_sequence(folder, roi=(2, 1, 8, 5), direction=direction,
                            px_per_mm=(10.0, 12.0))
        np.testing.assert_array_equal(seq[0], expected)
        assert seq.shape == expected.shape
        swapped = direction in ("+y", "-y")
        assert (seq.px_per_mm_x, seq.px_per_mm_y) == ((12.0, 10.0) if swapped else (10.0, 12.0))
    with pytest.raises(InputError, match="roi"):
        open_sequence(folder, roi=(0, 0, 20, 3))
    with pytest.raises(InputError, match="direction"):
        open_sequence(folder, direction="up")
    with pytest.raises(InputError, match="px_per_mm: expected positive finite pixels per mm"):
        open_sequence(folder, px_per_mm=-1.0)
    cal = Calibration(20.0, 20.0, 0.1, 0.1, "manual", "test")
    seq = open_sequence(folder, px_per_mm=cal)
    assert seq.calibration is cal and seq.info()["px_per_mm_x"] == 20.0


def test_reads_are_lazy_and_one_at_a_time(tmp_path, monkeypatch):
    folder = _write_folder(tmp_path / "s", range(1, 11))
    calls = []
    real = sequence_module.tifffile.imread

    def counting(path, *args, **kwargs):
        calls.append(Path(path).name)
        return real(path, *args, **kwargs)

    monkeypatch.setattr(sequence_module.tifffile, "imread", counting)
    seq = open_sequence(folder)
    assert calls == ["ir000001.tif"]  # opening reads only the first frame
    calls.clear()
    iterator = iter(seq)
    next(iterator)
    next(iterator)
    assert calls == ["ir000002.tif"]  # the first frame, read at opening, is held once
    next(iterator)
    assert calls == ["ir000002.tif", "ir000003.tif"]
    seq[0]
    assert calls[-1] == "ir000001.tif"  # no frame cache: read again
    assert not any(isinstance(v, np.ndarray) and v.ndim >= 2 for v in vars(seq).values())


def test_stack_with_fps_and_timestamps(tmp_path):
    stack = np.stack([np.full((5, 7), k, np.uint16) for k in range(6)])
    path = tmp_path / "stack.tif"
    tifffile.imwrite(path, stack, photometric="minisblack")
    seq = open_sequence(path, fps=12.0)
    assert seq.kind == "stack" and len(seq) == 6 and seq.shape == (5, 7)
    assert [int(f[0, 0]) for f in seq] == list(range(6))
    np.testing.assert_allclose(seq.times_s, np.arange(6) / 12.0, atol=1e-12)
    (tmp_path / "stack.txt").write_text("1 0.0\n2 0.1\n4 0.3\n5 0.4\n6 0.5\n9 0.8\n")
    seq = open_sequence(path)
    assert seq.frame_numbers.tolist() == [1, 2, 4, 5, 6, 9]
    assert seq.dropped_frames == [3, 7, 8]
    assert int(seq[5][0, 0]) == 5
    with pytest.raises(InputError, match="6 lines"):
        open_sequence(path, timestamps=_text(tmp_path / "short.txt", "1 0.0\n"))


def test_compressed_stack_pages(tmp_path):
    path = tmp_path / "z.tif"
    stack = np.stack([np.full((4, 4), k, np.uint8) for k in range(3)])
    tifffile.imwrite(path, stack, photometric="minisblack", compression="zlib")
    seq = open_sequence(path, fps=5.0)
    assert [int(f[1, 1]) for f in seq] == [0, 1, 2]


def _text(path, text):
    path.write_text(text)
    return path


def test_avi(tmp_path):
    path = tmp_path / "run.avi"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 10.0, (32, 24),
                             isColor=False)
    assert writer.isOpened()
    for k in range(7):
        writer.write(np.full((24, 32), 20 + 30 * k, np.uint8))
    writer.release()
    seq = open_sequence(path, fps=10.0)
    assert seq.kind == "video" and len(seq) == 7 and seq.shape == (24, 32)
    assert seq.dtype == np.uint8
    levels = [int(f[12, 16]) for f in seq]
    np.testing.assert_allclose(levels, [20 + 30 * k for k in range(7)], atol=4)
    assert abs(int(seq[3][12, 16]) - 110) <= 4  # seek back
    assert abs(int(seq[1][12, 16]) - 50) <= 4
    seq.close()
    _text(tmp_path / "run.txt", "".join(f"{k + 1} {k * 0.1:.3f}\n" for k in range(7)))
    with open_sequence(path) as seq:
        assert seq.report.layout == "index seconds"


def test_rendered_sequences_drops_exact(tmp_path):
    for seed, fraction in [(11, 0.1), (12, 0.07), (13, 0.1)]:
        spec = WaveSpec(name="w", shape=(24, 48), n_frames=60, drop_fraction=fraction,
                        drop_run_max=3, jitter_s=0.001, seed=seed, supersample=1)
        truth = render_sequence(spec, tmp_path / f"s{seed}")
        seq = open_sequence(tmp_path / f"s{seed}")
        assert seq.dropped_frames == truth["dropped_frames"]
        assert len(truth["dropped_frames"]) == round(fraction * 60)
        assert seq.frame_numbers.tolist() == truth["frame_numbers"]
        assert seq.report.long_intervals == []
        t_rec = np.array([f["t_recorded_s"] for f in truth["frames"]])
        np.testing.assert_allclose(seq.times_s, t_rec - t_rec[0], atol=2e-6)
        assert seq.fps == pytest.approx(12.0, rel=0.02)


def test_fixtures_open():
    seq = open_sequence(FIXTURES / "wave_tif16")
    truth = json.loads((FIXTURES / "wave_tif16" / "truth.json").read_text())
    assert seq.dropped_frames == truth["dropped_frames"] == [13, 22]
    seq = open_sequence(FIXTURES / "wave_png8")
    assert seq.dtype == np.uint8 and seq.report.midnight_wraps == [8]
    np.testing.assert_allclose(seq.times_s, np.arange(16) / 12.0, atol=2e-6)


# -- bad inputs: one clear InputError naming the file ------------------------------------


def test_empty_folder(tmp_path):
    with pytest.raises(InputError, match=r"empty: frames: expected image files named"):
        open_sequence(_mkdir(tmp_path / "empty"))


def _mkdir(path):
    path.mkdir()
    return path


def test_mixed_extensions(tmp_path):
    folder = _write_folder(tmp_path / "m", [1, 2])
    cv2.imwrite(str(folder / "ir000003.png"), np.zeros((6, 9), np.uint8))
    with pytest.raises(InputError, match=r"extensions: expected one image format.*png.*tif"):
        open_sequence(folder)


def test_several_names_need_a_choice(tmp_path):
    folder = _write_folder(tmp_path / "n", [1, 2], name="a")
    _write_folder(folder, [1, 2], name="b")
    with pytest.raises(InputError, match="one sequence name"):
        open_sequence(folder)
    assert len(open_sequence(folder, name="b")) == 2


def test_corrupt_and_truncated_images(tmp_path):
    folder = _write_folder(tmp_path / "c", [1, 2, 3, 4], shape=(64, 64))
    (folder / "ir000003.tif").write_bytes(b"not a tiff at all")
    data = (folder / "ir000004.tif").read_bytes()
    (folder / "ir000004.tif").write_bytes(data[: len(data) // 2])
    seq = open_sequence(folder)
    assert int(seq[1][0, 0]) == 2
    with pytest.raises(InputError, match=r"ir000003\.tif: image: expected a readable"):
        seq[2]
    with pytest.raises(InputError, match=r"ir000004\.tif: image"):
        seq[3]
    (folder / "ir000001.tif").write_bytes(b"")
    with pytest.raises(InputError, match=r"ir000001\.tif: image"):
        open_sequence(folder)


def test_truncated_png(tmp_path):
    folder = _write_folder(tmp_path / "p", [1, 2], ext="png", shape=(64, 64))
    data = (folder / "ir000002.png").read_bytes()
    (folder / "ir000002.png").write_bytes(data[:40])
    seq = open_sequence(folder)
    with pytest.raises(InputError, match=r"ir000002\.png: image"):
        seq[1]


def test_inconsistent_frame_shape(tmp_path):
    folder = _write_folder(tmp_path / "s", [1, 2])
    tifffile.imwrite(folder / "ir000002.tif", np.zeros((3, 3), np.uint16))
    with pytest.raises(InputError, match=r"ir000002\.tif: image: expected \(6, 9\) uint16"):
        open_sequence(folder)[1]


def test_rgb_and_float_frames_refused(tmp_path):
    folder = tmp_path / "rgb"
    folder.mkdir()
    cv2.imwrite(str(folder / "x000001.png"), np.zeros((4, 4, 3), np.uint8))
    with pytest.raises(InputError, match="grayscale"):
        open_sequence(folder, fps=1.0)
    tifffile.imwrite(tmp_path / "f.tif", np.zeros((4, 4), np.float32))
    with pytest.raises(InputError, match="uint8 or uint16"):
        read_image(tmp_path / "f.tif")


def test_unreadable_timestamp_line(tmp_path):
    folder = _write_folder(tmp_path / "t", [1, 2, 3])
    (folder / "ir.txt").write_text("1 0.0\n2 0.1\n3 0,1,2\n")
    with pytest.raises(InputError) as err:
        open_sequence(folder)
    assert str(err.value).startswith(f"{folder / 'ir.txt'}: line 3: expected")


def test_missing_path_and_unknown_type(tmp_path):
    with pytest.raises(InputError, match="existing folder"):
        open_sequence(tmp_path / "nope")
    _text(tmp_path / "x.csv", "1")
    with pytest.raises(InputError, match=r"a folder, a \.tif/\.tiff stack or an \.avi"):
        open_sequence(tmp_path / "x.csv")
    _text(tmp_path / "bad.avi", "garbage")
    with pytest.raises(InputError, match=r"bad\.avi"):
        open_sequence(tmp_path / "bad.avi", fps=1.0)


def test_iteration_memory_is_bounded(tmp_path):
    import tracemalloc

    folder = _write_folder(tmp_path / "big", range(1, 41), shape=(256, 256))
    frame_bytes = 256 * 256 * 2
    tracemalloc.start()
    try:
        seq = open_sequence(folder)
        tracemalloc.reset_peak()
        total = 0
        for frame in seq:
            total += int(frame[0, 0])
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert total == sum(range(1, 41))
    assert peak < 4 * frame_bytes  # 40 frames read, never more than a few in memory
