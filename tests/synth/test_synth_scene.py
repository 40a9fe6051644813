"""Bonding-wave scenes and the lab-folder writer: geometry, truth, determinism."""

import hashlib
import json
import math
from pathlib import Path

import numpy as np
import pytest

from bondlab.errors import InputError
from bondlab.io import open_sequence
from bondlab.synth import (
    WaveSpec,
    choose_dropped_frames,
    front_positions_m,
    gap_field,
    gap_profile,
    render_sequence,
    render_wave_frame,
    transmission,
    truth_lines_px,
)
from bondlab.synth.__main__ import main as synth_main
from bondlab.synth.render import BONDED_FRACTION

FIXTURES = Path(__file__).resolve().parents[2] / "fixtures"
LAMBDA = 1.1e-6


def test_profiles():
    spec = WaveSpec(cushion_m=30e-6, ramp_m=4e-3)
    s = np.array([-1e-3, 0.0, 1e-3, 4e-3, 9e-3])
    np.testing.assert_allclose(gap_profile(spec)(np.maximum(s, 0)),
                               30e-6 * np.clip(np.maximum(s, 0) / 4e-3, 0, 1) ** 1.5,
                               rtol=1e-14)
    cubic = gap_profile(WaveSpec(profile="cubic", cushion_m=30e-6, ramp_m=4e-3))
    sh = 0.5
    assert float(cubic(np.array([2e-3]))[0]) == pytest.approx(15e-6 * (3 * sh**2 - sh**3),
                                                            rel=1e-14)
    table = gap_profile(WaveSpec(profile=([0.0, 1e-3, 2e-3], [0.0, 1e-6, 5e-6])))
    np.testing.assert_allclose(table(np.array([0.5e-3, 1.5e-3, 3e-3])), [0.5e-6, 3e-6, 5e-6],
                               rtol=1e-12)
    func = gap_profile(WaveSpec(profile=lambda s: 1e-3 * s))
    assert float(func(np.array([2e-3]))[0]) == pytest.approx(2e-6, rel=1e-12)
    with pytest.raises(InputError, match="profile"):
        gap_profile(WaveSpec(profile="quartic"))
    with pytest.raises(InputError, match="profile"):
        gap_profile(WaveSpec(profile=([0.0, 0.0], [1.0, 2.0])))


def test_first_dark_fringe_sits_at_quarter_wave_ahead_of_truth():
    spec = WaveSpec(shape=(40, 400), px_per_mm_x=40.0, x0_m=3e-3, cushion_m=30e-6, ramp_m=6e-3,
                    noise_rel=0.0, blur_px=0.0, vignetting=0.0, supersample=1)
    img = render_wave_frame(spec, 0.0).astype(float)
    row = truth_lines_px(spec)[1]
    x_f_px = front_positions_m(spec, 0.0, [row])[0] * spec.px_per_m_x
    s_dark_m = spec.ramp_m * (LAMBDA / 4 / spec.cushion_m) ** (2 / 3)  # g(s) = λ/4
    profile = img[row]
    start = int(x_f_px)
    j = start + int(np.argmin(profile[start:start + 16]))  # 2nd dark fringe at +22 px
    assert j == pytest.approx(x_f_px + s_dark_m * spec.px_per_m_x, abs=1.0)
    assert profile[start - 5] == pytest.approx(BONDED_FRACTION * 65535, rel=1e-4)


def test_front_geometry_tilt_bow_and_stop():
    spec = WaveSpec(shape=(100, 200), velocity_m_s=0.03, x0_m=2e-3, stop_x_m=5e-3,
                    tilt_rad=0.1, bow_m=0.4e-3)
    top, bottom = spec.beam_edges
    y_c = (top + bottom - 1) / 2
    x_mid = front_positions_m(spec, 0.05, [y_c])[0]
    assert x_mid == pytest.approx(2e-3 + 0.03 * 0.05, abs=1e-15)
    edge = front_positions_m(spec, 0.05, [top])[0]
    half_m = (bottom - top) / 2 / spec.px_per_m_y
    expected = x_mid + math.tan(0.1) * (top - y_c) / spec.px_per_m_y - 0.4e-3 * (
        (top - y_c) / ((bottom - top) / 2)) ** 2
    assert edge == pytest.approx(expected, abs=1e-12)
    assert half_m > 0
    assert front_positions_m(spec, 10.0, [y_c])[0] == pytest.approx(5e-3, abs=1e-15)


def test_cavity_bubble_blade_and_beam_edges():
    spec = WaveSpec(shape=(100, 300), px_per_mm_x=20.0, x0_m=10e-3, noise_rel=0.0, blur_px=0.0,
                    vignetting=0.0, cavities=((2.0e-3, 2.5e-3, 0.4e-6),),
                    bubbles=((4e-3, 3.5e-3, 0.6e-3, LAMBDA / 4),), blade_x_m=13e-3)
    gap = gap_field(spec, 0.0)
    img = render_wave_frame(spec, 0.0).astype(float)
    scale = BONDED_FRACTION * 65535
    row_cavity = int(2.25e-3 * spec.px_per_m_y)
    assert gap[row_cavity, 20] == pytest.approx(0.4e-6, rel=1e-12)  # behind the front
    assert img[row_cavity, 20] == pytest.approx(scale * float(transmission(0.4e-6)), abs=1)
    bx, by = int(4e-3 * spec.px_per_m_x), int(3.5e-3 * spec.px_per_m_y)
    assert gap[by, bx] == pytest.approx(LAMBDA / 4, rel=1e-12)
    assert img[by, bx] < 0.5 * scale  # bubble centre on the first dark fringe
    assert img[50, 280] < 0.05 * scale  # blade
    assert img[2, 20] == pytest.approx(0.15 * scale, abs=1)  # off beam
    assert img[70, 20] == pytest.approx(scale, abs=1)  # bonded


def test_particles_are_seeded():
    a = WaveSpec(n_particles=3, seed=4)
    from bondlab.synth.scene import particle_bubbles

    assert particle_bubbles(a) == particle_bubbles(WaveSpec(n_particles=3, seed=4))
    assert particle_bubbles(a) != particle_bubbles(WaveSpec(n_particles=3, seed=5))
    assert len(particle_bubbles(a)) == 3


@pytest.mark.parametrize(("n", "fraction", "run_max"), [(50, 0.1, 3), (120, 0.1, 5),
                                                        (30, 0.05, 1), (200, 0.1, 2)])
def test_drops_in_runs(n, fraction, run_max):
    for seed in range(5):
        dropped = choose_dropped_frames(WaveSpec(n_frames=n, drop_fraction=fraction,
                                                 drop_run_max=run_max, seed=seed))
        assert len(dropped) == round(fraction * n)
        assert 1 not in dropped and n not in dropped
        runs = np.split(np.array(dropped), np.flatnonzero(np.diff(dropped) > 1) + 1)
        assert max(len(r) for r in runs) <= run_max


def test_render_sequence_writes_lab_format(tmp_path):
    spec = WaveSpec(name="ir", shape=(30, 80), n_frames=20, drop_fraction=0.1, jitter_s=0.002,
                    seed=9, ext="png", bit_depth=8, timestamp_layout="filename seconds",
                    separator=" ", decimal_comma=True)
    truth = render_sequence(spec, tmp_path / "seq")
    names = sorted(p.name for p in (tmp_path / "seq").iterdir())
    assert "ir.txt" in names and "truth.json" in names
    frames = [n for n in names if n.endswith(".png")]
    assert frames == [f"ir{n:06d}.png" for n in truth["frame_numbers"]]
    for n in truth["dropped_frames"]:
        assert f"ir{n:06d}.png" not in names
    on_disk = json.loads((tmp_path / "seq" / "truth.json").read_text())
    assert on_disk == json.loads(json.dumps(truth))
    assert truth["lines_px"] == truth_lines_px(spec)
    assert truth["px_per_mm_x"] == truth["px_per_mm_y"] == 10.0
    assert truth["px_mm_x"] == truth["px_mm_y"] == 10.0  # the names before, one release
    first, last = truth["frames"][0], truth["frames"][-1]
    dt = last["t_true_s"] - first["t_true_s"]
    for k in range(3):
        v = (last["front_x_m"][k] - first["front_x_m"][k]) / dt
        assert v == pytest.approx(spec.velocity_m_s, rel=1e-9)
    seq = open_sequence(tmp_path / "seq")
    assert seq.dropped_frames == truth["dropped_frames"]
    assert seq.dtype == np.uint8 and seq.shape == (30, 80)
    # re-rendering a shorter sequence into the same folder leaves no stale frames
    render_sequence(WaveSpec(name="ir", shape=(30, 80), n_frames=5, ext="png", bit_depth=8),
                    tmp_path / "seq")
    assert len(open_sequence(tmp_path / "seq")) == 5


def test_spec_validation():
    with pytest.raises(InputError, match="WaveSpec: ext"):
        WaveSpec(ext="gif").validate()
    with pytest.raises(InputError, match="bit_depth"):
        WaveSpec(ext="jpg", bit_depth=16).validate()
    with pytest.raises(InputError, match="beam_edges_px"):
        WaveSpec(beam_edges_px=(50, 10)).validate()


def _digest(root: Path) -> dict:
    return {str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.rglob("*")) if p.is_file()}


def test_fixtures_are_regenerated_identically(tmp_path, capsys):
    assert synth_main(["fixtures", str(tmp_path / "fx")]) == 0
    assert "wave_tif16" in capsys.readouterr().out
    assert _digest(tmp_path / "fx") == _digest(FIXTURES)
    total = sum(p.stat().st_size for p in FIXTURES.rglob("*") if p.is_file())
    assert total < 5 * 2**20
