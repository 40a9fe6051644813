"""Front tracking on rendered sequences and the velocity with its status
(bondlab.vision.track), against the renderer's ground truth."""

import math

import numpy as np
import pandas as pd
import pytest
import tifffile

from bondlab.errors import InputError
from bondlab.io import Calibration, open_sequence
from bondlab.synth import WaveSpec, front_positions_m, render_sequence, render_wave_frame
from bondlab.vision import (
    STATUSES,
    beam_edges,
    bonded_strips,
    front_velocity,
    measuring_lines,
    track_fronts,
)

BASE = {"shape": (120, 400), "n_frames": 30, "fps": 12.0, "velocity_m_s": 0.012,
        "x0_m": 4e-3, "supersample": 2, "seed": 1}


def scene(tmp_path, name="seq", **overrides):
    spec = WaveSpec(**{**BASE, **overrides})
    folder = tmp_path / name
    truth = render_sequence(spec, folder)
    return spec, folder, truth


def position_errors_px(spec, truth, tracked, exclude_bubbles=True):
    """Tracked − true contact line (px) per line, for frames where the line saw the front
    and (optionally) no particle bubble sits on the band near the front."""
    t_true = {f["frame"]: f["t_true_s"] for f in truth["frames"]}
    out = {}
    for line in tracked.lines.itertuples():
        d = tracked.fronts[(tracked.fronts["line"] == line.line)
                           & np.isfinite(tracked.fronts["x_m"])]
        errors = []
        for frame, x_m in zip(d["frame"], d["x_m"], strict=True):
            x_true = front_positions_m(spec, t_true[frame], [line.row])[0]
            near_bubble = any(
                abs(yb * spec.px_per_m_y - line.row) < rb * spec.px_per_m_y + line.width_px / 2
                and abs(xb - x_true) * spec.px_per_m_x < rb * spec.px_per_m_x + 6
                for xb, yb, rb, _ in truth["bubbles"]
            )
            if not (exclude_bubbles and near_bubble):
                errors.append((x_m - x_true) * spec.px_per_m_x)
        out[line.line] = np.array(errors)
    return out


def rms_about_offset(errors):
    return float(np.sqrt(np.mean((errors - errors.mean()) ** 2)))


CONDITIONS = {
    "10fps-noise1-16bit": {"fps": 10.0, "velocity_m_s": 0.01},
    "15fps-noise4-16bit": {"fps": 15.0, "noise_rel": 0.04},
    "12fps-noise4-8bit": {"noise_rel": 0.04, "bit_depth": 8},
    "8bit-png-noise2": {"bit_depth": 8, "ext": "png", "noise_rel": 0.02},
    "drops10-jitter": {"drop_fraction": 0.1, "jitter_s": 1e-3, "seed": 4},
    "tilt+3-curved": {"tilt_rad": math.radians(3.0), "bow_m": 1e-3},
    "tilt-3": {"tilt_rad": -math.radians(3.0), "noise_rel": 0.02},
    "strong-fringes": {"ramp_m": 30e-3, "blur_px": 0.5, "coherence_gap_m": 60e-6},
    "weak-fringes": {"coherence_gap_m": 5e-6, "blur_px": 1.5, "noise_rel": 0.02},
    "bubbles": {"n_particles": 10},
    "bubbles-noise3": {"n_particles": 10, "noise_rel": 0.03, "seed": 5},
}


@pytest.mark.parametrize("name", list(CONDITIONS))
def test_velocity_and_positions_against_truth(tmp_path, name):
    spec, folder, truth = scene(tmp_path, **CONDITIONS[name])
    with open_sequence(folder, px_per_mm=spec.px_per_mm_x) as seq:
        tracked = track_fronts(seq)
    result = front_velocity(tracked)
    assert result.status == "steady"
    assert abs(result.velocity_m_s / spec.velocity_m_s - 1) < 0.01
    assert result.dropped_frames == truth["dropped_frames"]
    assert len(result.lines) == 3
    for line in result.lines:
        assert line.status == "steady"
        assert abs(line.velocity_m_s / spec.velocity_m_s - 1) < 0.01
        # the uncertainty is honest: the error is within 4 u (plus 0.05 % for the offset
        # drift with vignetting)
        assert abs(line.velocity_m_s - spec.velocity_m_s) < (
            4 * line.velocity_u_m_s + 5e-4 * spec.velocity_m_s)
    for line, errors in position_errors_px(spec, truth, tracked).items():
        assert errors.size >= 15, line
        assert rms_about_offset(errors) <= 0.5, (line, rms_about_offset(errors))
        assert 0.0 < errors.mean() < 8.0     # the intensity edge is ahead of the contact line


def test_jitter_shows_in_the_uncertainty(tmp_path):
    spec, folder, _ = scene(tmp_path, jitter_s=4e-3, seed=2)
    result = front_velocity(track_fronts(open_sequence(folder, px_per_mm=spec.px_per_mm_x)))
    assert 2e-3 < result.timestamp_jitter_s < 8e-3
    assert abs(result.velocity_m_s / spec.velocity_m_s - 1) < 0.01
    assert result.velocity_u_m_s > 1e-4 * spec.velocity_m_s
    assert abs(result.velocity_m_s - spec.velocity_m_s) < 4 * result.velocity_u_m_s


def test_stopping_front(tmp_path):
    spec, folder, _ = scene(tmp_path, stop_x_m=20e-3)
    result = front_velocity(track_fronts(open_sequence(folder, px_per_mm=spec.px_per_mm_x)))
    t_stop = (spec.stop_x_m - spec.x0_m) / spec.velocity_m_s           # 1.333 s
    assert result.status == "stopped"
    assert abs(result.velocity_m_s / spec.velocity_m_s - 1) < 0.01     # before it stopped
    assert t_stop - 2e-6 <= result.stop_t_s <= t_stop + 1.0 / spec.fps + 2e-6  # file: µs
    assert abs(result.stop_x_m - spec.stop_x_m) < 3e-4                 # edge offset < 3 px
    for line in result.lines:
        assert line.status == "stopped" and line.t_end_s < t_stop


def test_front_at_rest_from_the_start(tmp_path):
    spec, folder, _ = scene(tmp_path, stop_x_m=10e-3, x0_m=10e-3, n_frames=12)
    result = front_velocity(track_fronts(open_sequence(folder, px_per_mm=spec.px_per_mm_x)))
    assert result.status == "stopped" and result.velocity_m_s is None
    assert result.stop_t_s == 0.0


def test_too_fast_front_gives_a_lower_bound(tmp_path):
    spec, folder, _ = scene(tmp_path, velocity_m_s=0.5, n_frames=10)
    result = front_velocity(track_fronts(open_sequence(folder, px_per_mm=spec.px_per_mm_x)))
    assert result.status == "too_fast"
    assert result.velocity_m_s is None and result.velocity_u_m_s is None
    assert 0.3 < result.velocity_lower_bound_m_s <= spec.velocity_m_s
    assert all(ln.status == "too_fast" and ln.frames_seen < 3 for ln in result.lines)


def test_front_leaving_the_field_half_way(tmp_path):
    spec, folder, _ = scene(tmp_path, velocity_m_s=0.03)
    result = front_velocity(track_fronts(open_sequence(folder, px_per_mm=spec.px_per_mm_x)))
    t_leave = ((spec.shape[1] - 1) / spec.px_per_m_x - spec.x0_m) / spec.velocity_m_s
    assert result.status == "steady"
    assert abs(result.velocity_m_s / spec.velocity_m_s - 1) < 0.01
    for line in result.lines:
        assert line.t_end_s < t_leave < 2.5 / 2 + 0.1
        assert line.n_points >= 12
    assert result.frames_used < spec.n_frames


def test_no_front(tmp_path):
    spec, folder, _ = scene(tmp_path, x0_m=60e-3, velocity_m_s=0.0, n_frames=6)  # unbonded
    result = front_velocity(track_fronts(open_sequence(folder, px_per_mm=spec.px_per_mm_x)))
    assert result.status == "no_front" and result.velocity_m_s is None
    assert result.frames_used == 0


def test_cavity_stripes_one_front_per_bonded_strip(tmp_path):
    cavities = tuple((y0, y0 + 1e-3, 10e-6) for y0 in (3e-3, 5.5e-3, 8e-3, 10.5e-3, 13e-3))
    spec, folder, _ = scene(tmp_path, shape=(200, 400), cavities=cavities, noise_rel=0.02)
    tracked = track_fronts(open_sequence(folder, px_per_mm=spec.px_per_mm_x))
    strips = tracked.metadata["strips_px"]
    assert len(strips) == 6 and len(tracked.lines) == 6
    for (r0, r1), line in zip(strips, tracked.lines.itertuples(), strict=True):
        assert r0 <= line.row < r1
        assert not any(y0 * 1e4 <= line.row < y1 * 1e4 for y0, y1, _ in cavities)
    result = front_velocity(tracked)
    assert result.status == "steady"
    for line in result.lines:
        assert abs(line.velocity_m_s / spec.velocity_m_s - 1) < 0.02
    # off: the three default lines, whatever the cavities
    assert len(track_fronts(open_sequence(folder, px_per_mm=10.0), strips="off").lines) == 3


def _write_stack(path, frames):
    tifffile.imwrite(path, np.stack(frames), photometric="minisblack")


@pytest.mark.parametrize("direction", ["-x", "+y", "-y"])
def test_direction(tmp_path, direction):
    spec = WaveSpec(**{**BASE, "n_frames": 16, "shape": (100, 300)})
    frames = [render_wave_frame(spec, k / spec.fps) for k in range(spec.n_frames)]
    turn = {"-x": lambda f: f[:, ::-1], "+y": lambda f: f.T, "-y": lambda f: f.T[::-1]}
    _write_stack(tmp_path / "stack.tif", [turn[direction](f) for f in frames])
    seq = open_sequence(tmp_path / "stack.tif", fps=spec.fps, direction=direction,
                        px_per_mm=spec.px_per_mm_x)
    result = front_velocity(track_fronts(seq))
    assert result.status == "steady"
    assert abs(result.velocity_m_s / spec.velocity_m_s - 1) < 0.01
    assert result.metadata["direction"] == direction


def test_roi_and_n_lines(tmp_path):
    spec, folder, _truth = scene(tmp_path, n_frames=20)
    seq = open_sequence(folder, px_per_mm=spec.px_per_mm_x, roi=(0, 0, 300, 120))
    tracked = track_fronts(seq, lines=5, width_px=5)
    assert tracked.lines["row"].tolist() == [28, 44, 60, 76, 92]   # (i+1)/6 of rows 12-108
    assert set(tracked.lines["width_px"]) == {5}
    assert tracked.metadata["roi"] == [0, 0, 300, 120]
    result = front_velocity(tracked)
    assert len(result.lines) == 5 and result.status == "steady"
    assert abs(result.velocity_m_s / spec.velocity_m_s - 1) < 0.01


def test_table_metadata_and_calibration_uncertainty(tmp_path):
    _spec, folder, truth = scene(tmp_path, n_frames=16)
    cal = Calibration(10.0, 10.0, u_x=0.05, u_y=0.05, method="disk-ellipse", source="disk")
    tracked = track_fronts(open_sequence(folder, px_per_mm=cal), contour=True)
    fronts = tracked.fronts
    assert list(fronts.columns) == ["frame", "t_s", "line", "y_m", "x_m", "quality"]
    assert len(fronts) == 3 * len(truth["frame_numbers"])
    assert fronts["frame"].tolist()[::3] == truth["frame_numbers"]
    assert np.allclose(sorted(set(fronts["y_m"])), [r / 1e4 for r in truth["lines_px"]])
    assert fronts["quality"].between(0.3, 1.0).all()
    meta = tracked.metadata
    assert meta["calibration"]["u_x"] == 0.05 and meta["calibration"]["method"] == "disk-ellipse"
    assert meta["beam_edges_px"] == truth["beam_edges_px"]
    for key in ("sigma_px", "method", "min_snr", "n_lines", "strips", "lines", "direction"):
        assert key in meta
    result = front_velocity(tracked)
    assert result.velocity_u_m_s >= 0.005 * result.velocity_m_s * 0.99   # 0.5 % scale
    assert result.metadata["window"] == "auto"
    # whole contour: every beam row, the true front shape within 0.5 px after the offset
    contours = tracked.contours
    assert isinstance(contours, pd.DataFrame)
    assert set(contours["frame"]) == set(truth["frame_numbers"])
    first = contours[contours["frame"] == 1]
    assert len(first) == truth["beam_edges_px"][1] - truth["beam_edges_px"][0]


def test_contour_shape_on_a_curved_front(tmp_path):
    spec, folder, truth = scene(tmp_path, n_frames=8, bow_m=0.8e-3,
                                tilt_rad=math.radians(2.0))
    tracked = track_fronts(open_sequence(folder, px_per_mm=spec.px_per_mm_x), contour=True)
    top, bottom = truth["beam_edges_px"]
    for frame in truth["frames"]:
        c = tracked.contours[tracked.contours["frame"] == frame["frame"]]
        rows = np.rint(c["y_m"].to_numpy() * 1e4).astype(int)
        inner = (rows >= top + 4) & (rows < bottom - 4)
        x_true = front_positions_m(spec, frame["t_true_s"], rows[inner]) * 1e4
        err = c["x_m"].to_numpy()[inner] * 1e4 - x_true
        assert np.isfinite(err).all()
        assert rms_about_offset(err) < 0.5


def test_geometry_helpers():
    img = np.full((50, 80), 100.0)
    img[10:40] = 900.0
    assert beam_edges(img) == (10, 40)
    assert beam_edges(np.full((20, 30), 500.0)) == (0, 20)
    assert bonded_strips(img, (10, 40)) == [(10, 40)]
    lines = measuring_lines([(20, 180)], 3)
    assert lines["row"].tolist() == [60, 100, 140] and lines["width_px"].tolist() == [15] * 3
    strips = measuring_lines([(0, 20), (30, 60)])
    assert strips["row"].tolist() == [9, 44] and strips["width_px"].tolist() == [15, 15]
    with pytest.raises(InputError):
        measuring_lines([(0, 10)], 0)
    with pytest.raises(InputError):
        beam_edges(np.zeros((2, 3, 4)))
    assert STATUSES == ("steady", "drifting", "stopped", "too_fast", "too_few_frames",
                        "no_front")


def test_bad_inputs(tmp_path):
    _spec, folder, _ = scene(tmp_path, n_frames=4, shape=(60, 160))
    with pytest.raises(InputError, match="px_mm"):
        track_fronts(open_sequence(folder))                       # no pixel scale
    seq = open_sequence(folder, px_per_mm=10.0)
    with pytest.raises(InputError, match="method"):
        track_fronts(seq, method="canny")
    with pytest.raises(InputError, match="strips"):
        track_fronts(seq, strips="maybe")
    with pytest.raises(InputError, match="lines"):
        track_fronts(seq, lines=0)
    with pytest.raises(InputError):
        track_fronts(seq[0:0])
    assert track_fronts(seq, calibration=12.5).px_per_m == (12500.0, 12500.0)


def _stack_of_positions(path, positions_m, **overrides):
    """Render one frame per contact-line position (a front with any x(t)) into a stack."""
    from dataclasses import replace

    spec = WaveSpec(**{**BASE, **overrides})
    frames = [render_wave_frame(replace(spec, x0_m=float(x), velocity_m_s=0.0), 0.0,
                                rng=np.random.default_rng([spec.seed, k]))
              for k, x in enumerate(positions_m)]
    _write_stack(path, frames)
    return spec


def test_initiation_transient_is_left_out_of_the_steady_window(tmp_path):
    t = np.arange(30) / 12.0
    v, amplitude, tau = 0.012, 1.8e-3, 0.15       # starts at rest, then 12 mm/s
    x = 4e-3 + v * t - amplitude * (1.0 - np.exp(-t / tau))
    spec = _stack_of_positions(tmp_path / "transient.tif", x, noise_rel=0.02)
    seq = open_sequence(tmp_path / "transient.tif", fps=12.0, px_per_mm=spec.px_per_mm_x)
    result = front_velocity(track_fronts(seq))
    assert result.status == "steady"
    assert abs(result.velocity_m_s / v - 1) < 0.002
    whole = np.polyfit(t, x, 1)[0]
    assert abs(whole / v - 1) > 0.02              # a fit over the whole record would not
    for line in result.lines:
        assert 0.5 < line.t_start_s < 1.5


def test_front_never_caught_is_too_fast(tmp_path):
    # unbonded on frame 1, bonded everywhere on frame 2: crossed 40 mm in 1/12 s
    t = np.arange(6) / 12.0
    spec = _stack_of_positions(tmp_path / "fast.tif", -5e-3 + 0.6 * t)
    seq = open_sequence(tmp_path / "fast.tif", fps=12.0, px_per_mm=spec.px_per_mm_x)
    result = front_velocity(track_fronts(seq))
    assert result.status == "too_fast" and result.velocity_m_s is None
    assert 0.3 < result.velocity_lower_bound_m_s <= 0.6


def test_calibration_argument_follows_the_direction(tmp_path):
    _, folder, _ = scene(tmp_path, n_frames=4, shape=(60, 160))
    cal = Calibration(10.0, 20.0, u_x=0.1, u_y=0.4)
    along_x = track_fronts(open_sequence(folder), calibration=cal)
    assert along_x.px_per_m == (10000.0, 20000.0)
    assert along_x.scale_u_rel == pytest.approx(0.01)
    # the same camera scale, frames turned: the front now runs along the raw rows
    along_y = track_fronts(open_sequence(folder, direction="+y"), calibration=cal)
    assert along_y.px_per_m == (20000.0, 10000.0)
    assert along_y.scale_u_rel == pytest.approx(0.02)
