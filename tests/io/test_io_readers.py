"""Readers: TIFF stacks through one open file, videos through PyAV (container timestamps,
keyframe seeks), and Sequence.from_frames (any frames in hand can be tracked)."""

import fractions
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import tifffile

from bondlab.errors import InputError
from bondlab.io import Sequence, open_sequence
from bondlab.vision.track import front_velocity, track_fronts

FIXTURES = Path(__file__).resolve().parents[2] / "fixtures"


def _stack(rng, n=7, shape=(24, 32)):
    return rng.integers(0, 65535, (n, *shape)).astype(np.uint16)


@pytest.mark.parametrize("options", [{}, {"compression": "zlib"}, {"byteorder": ">"}],
                         ids=["contiguous", "zlib", "big-endian"])
def test_stack_pages_exact_in_any_order(tmp_path, rng, options):
    data = _stack(rng)
    path = tmp_path / "stack.tif"
    tifffile.imwrite(path, data, photometric="minisblack", **options)
    with open_sequence(path, fps=10.0) as seq:
        for k in (6, 0, 3, 3, 1, 5, 2, 4):
            frame = seq[k]
            assert frame.dtype == np.dtype(np.uint16) and frame.dtype.isnative
            np.testing.assert_array_equal(frame, data[k])
        assert seq._reader._tif is not None  # one file, held open
    assert seq._reader._tif is None  # closed with the sequence
    with pytest.raises(InputError, match="page 1: image: expected an open sequence"):
        seq[0]


def test_stack_truncated_after_open_is_one_error(tmp_path, rng):
    path = tmp_path / "stack.tif"
    tifffile.imwrite(path, _stack(rng), photometric="minisblack")
    seq = open_sequence(path, fps=10.0)
    with open(path, "r+b") as handle:  # the file loses its last pages while open
        handle.truncate(path.stat().st_size // 2)
    with pytest.raises(InputError, match=r"stack.tif page 7: image"):
        seq[6]
    seq.close()


def test_from_frames_tracks_like_the_folder():
    seq = open_sequence(FIXTURES / "wave_tif16", px_per_mm=10.0)
    frames = [seq[k] for k in range(len(seq))]
    times = seq.times_s
    mem = Sequence.from_frames(frames, times, frame_numbers=seq.frame_numbers, px_per_mm=10.0)
    shifted = Sequence.from_frames(frames, times + 100.0)  # kept relative to the first
    np.testing.assert_allclose(shifted.times_s, times, atol=1e-12)
    assert mem.kind == "frames" and mem.shape == seq.shape and mem.dtype == seq.dtype
    assert mem.dropped_frames == seq.dropped_frames == [13, 22]
    a, b = track_fronts(seq), track_fronts(mem)
    pd.testing.assert_frame_equal(a.fronts, b.fronts, check_exact=True)
    va, vb = front_velocity(a).to_dict(), front_velocity(b).to_dict()
    va["metadata"].pop("source"), vb["metadata"].pop("source")
    va["metadata"].pop("timestamps"), vb["metadata"].pop("timestamps")
    assert va == vb
    truth = json.loads((FIXTURES / "wave_tif16" / "truth.json").read_text())
    assert vb["velocity_m_s"] == pytest.approx(truth["velocity_m_s"], rel=0.01)
    # a 3D array, oriented and cropped like any sequence
    cube = np.stack(frames)
    turned = Sequence.from_frames(cube[:, :, ::-1], times, direction="-x",
                                  roi=(100, 0, 200, 64))  # raw columns 100..199
    np.testing.assert_array_equal(turned[3], frames[3][:, :100])


@pytest.mark.parametrize(("frames", "times", "numbers", "field"), [
    ([], [], None, "frames"),
    ([np.zeros((4, 4))] * 3, [0.0, 0.1], None, "times_s"),
    ([np.zeros((4, 4))] * 3, [0.0, 0.2, 0.1], None, "times_s"),
    ([np.zeros((4, 4))] * 3, [0.0, 0.1, np.nan], None, "times_s"),
    ([np.zeros((4, 4))] * 3, [0.0, 0.1, 0.2], [1, 3, 2], "frame_numbers"),
    ([np.zeros((4, 4, 3))] * 3, [0.0, 0.1, 0.2], None, "image"),
])
def test_from_frames_refuses_bad_input(frames, times, numbers, field):
    with pytest.raises(InputError, match=f"<frames>.*{field}"):
        Sequence.from_frames(frames, times, frame_numbers=numbers)


def _video(path: Path, codec: str, pix_fmt: str, frames, fps: int = 250, gop: int = 5):
    av = pytest.importorskip("av")  # the video extra; without it only .avi (OpenCV)
    with av.open(str(path), "w") as container:
        stream = container.add_stream(codec, rate=fractions.Fraction(fps, 1))
        stream.width, stream.height, stream.pix_fmt = frames[0].shape[1], frames[0].shape[0], \
            pix_fmt
        stream.codec_context.gop_size = gop
        fmt = "gray16le" if frames[0].dtype == np.uint16 else "gray"
        for image in frames:
            for packet in stream.encode(av.VideoFrame.from_ndarray(image, format=fmt)):
                container.mux(packet)
        for packet in stream.encode():
            container.mux(packet)
    return path


def _ramp(n, dtype, step):
    y, x = np.mgrid[0:48, 0:64]
    return [((x * 3 + y + step * k) % (np.iinfo(dtype).max // 2)).astype(dtype)
            for k in range(n)]


def test_video_16bit_lossless_with_container_times(tmp_path):
    frames = _ramp(20, np.uint16, 1000)
    path = _video(tmp_path / "run.mkv", "ffv1", "gray16le", frames, fps=250)
    with open_sequence(path) as seq:  # no --fps, no timestamp file: the container's
        assert seq.kind == "video" and len(seq) == 20 and seq.dtype == np.uint16
        assert seq.report.layout == "container"
        np.testing.assert_allclose(seq.times_s, np.arange(20) / 250.0, atol=1e-9)
        assert seq.fps == pytest.approx(250.0)
        for k in (19, 0, 7, 6, 12, 13, 2):  # backward and forward seeks
            np.testing.assert_array_equal(seq[k], frames[k])
    with open_sequence(path, fps=2000.0) as seq:  # --fps wins over the container
        assert seq.report.layout == "fps" and seq.fps == pytest.approx(2000.0)


def test_video_seeks_with_b_frames_equal_sequential_decoding(tmp_path):
    x = np.arange(64)[None, :] // 8
    frames = [np.broadcast_to(20 + 6 * k + x, (48, 64)).astype(np.uint8) for k in range(30)]
    path = _video(tmp_path / "run.mp4", "libx264", "gray", frames, fps=100, gop=8)
    with open_sequence(path) as seq:
        sequential = [f.copy() for f in seq]
        assert len(sequential) == 30
        np.testing.assert_allclose(seq.times_s, np.arange(30) / 100.0, atol=1e-9)
        for k in (29, 3, 17, 16, 0, 25, 8, 9):
            np.testing.assert_array_equal(seq[k], sequential[k])
        for k in range(30):  # lossy, but each frame is its own (levels 6 apart)
            assert abs(float(sequential[k].mean()) - float(frames[k].mean())) < 2.0


def test_avi_read_by_pyav_with_timestamps_file(tmp_path):
    import cv2

    pytest.importorskip("av")
    path = tmp_path / "run.avi"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 10.0, (32, 24),
                             isColor=False)
    for k in range(6):
        writer.write(np.full((24, 32), 20 + 30 * k, np.uint8))
    writer.release()
    (tmp_path / "run.txt").write_text("".join(f"{k + 1} {k * 0.004:.3f}\n" for k in range(6)))
    with open_sequence(path) as seq:  # the timestamp file wins over the container (10 fps)
        assert type(seq._reader).__name__ == "_PyAVReader"
        assert seq.fps == pytest.approx(250.0) and seq.report.layout == "index seconds"
        assert abs(int(seq[4][12, 16]) - 140) <= 4
