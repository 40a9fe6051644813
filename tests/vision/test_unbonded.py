"""Unbonded length on rendered stopped fronts (bondlab.vision.unbonded, bondlab.synth.blade)."""

import json

import numpy as np
import pytest
import tifffile
from typer.testing import CliRunner

from bondlab.cli import app
from bondlab.energy import adhesion_energy, fringe_offset
from bondlab.errors import InputError
from bondlab.synth.blade import render_stopped_front
from bondlab.vision.unbonded import annotate_unbonded, measure_unbonded, read_image

TB = 310e-6
PX_MM = 0.05
TOL_L = 0.1e-3  # acceptance: L within 0.1 mm of the truth


@pytest.mark.parametrize(
    ("L", "noise", "bit_depth", "blur", "supersample", "side"),
    [
        (0.020, 0.04, 8, 1.0, 3, "right"),
        (0.020, 0.01, 16, 2.0, 1, "left"),
        (0.035, 0.02, 16, 1.5, 3, "right"),
        (0.0625, 0.04, 8, 1.0, 1, "right"),
        (0.0625, 0.01, 16, 0.7, 3, "left"),
        (0.080, 0.03, 16, 2.0, 3, "right"),
        (0.100, 0.04, 16, 1.0, 3, "right"),
        (0.100, 0.01, 8, 1.5, 1, "left"),
    ],
)
def test_L_within_0p1_mm_on_rendered_fronts(L, noise, bit_depth, blur, supersample, side):
    sf = render_stopped_front(L, noise_rel=noise, bit_depth=bit_depth, blur_px=blur,
                              supersample=supersample, blade_side=side, rows=90,
                              rng=int(L * 1e4) + bit_depth)
    assert sf.image.dtype == (np.uint8 if bit_depth == 8 else np.uint16)
    r = measure_unbonded(sf.image, mm_per_px=PX_MM, tb=TB, b=1e-3)
    assert r.blade_side == side
    assert abs(r.L - L) < TOL_L
    assert abs(r.Lc - float(np.mean(sf.Lc_m))) < TOL_L
    assert abs(r.a - float(np.mean(sf.a_m))) < 0.05e-3
    assert r.L == pytest.approx(r.Lc + r.a + r.b, rel=1e-12)
    # the fringe-sequence fit agrees with the beam-theory a for the measured L
    assert r.a == pytest.approx(r.a_model, abs=0.05e-3)
    assert r.L_u >= r.b_u
    assert list(r.lines["line"]) == [0, 1, 2]
    for rec in r.lines.to_dict("records"):
        assert rec["n_extrema"] >= 2
        assert abs(rec["L_m"] - L) < TOL_L


def test_fringe_sequence_tests_the_beam_profile():
    L = 0.0625
    sf = render_stopped_front(L, noise_rel=0.02, rows=60, rng=5)
    r = measure_unbonded(sf.image, mm_per_px=PX_MM, tb=TB, b=1e-3, lines=2)
    for rec in r.lines.to_dict("records"):
        assert rec["n_extrema"] >= 10
        assert rec["profile_rms_m"] < 0.25 * PX_MM * 1e-3  # sub-pixel fit of the cubic
        assert rec["L_fit_m"] == pytest.approx(L, rel=0.01)  # free (x_c, L) fit
    # first extremum is the first dark fringe at g = λ/4
    ex = r.extrema[0]
    x_c = r.lines.loc[0, "x_contact_m"]
    assert ex[0] - x_c == pytest.approx(fringe_offset(L, TB), abs=0.05e-3)
    assert np.all(np.diff(ex) > 0)


def test_bowed_front_per_line():
    sf = render_stopped_front(0.05, front_sag_m=0.5e-3, noise_rel=0.02, rows=120, rng=9)
    r = measure_unbonded(sf.image, mm_per_px=PX_MM, tb=TB, b=1e-3, lines=3)
    rows = [30, 60, 90]
    for rec, row in zip(r.lines.to_dict("records"), rows, strict=True):
        assert abs(rec["L_m"] - sf.L_m[row]) < TOL_L
    assert r.lines["L_m"].iloc[0] > r.lines["L_m"].iloc[1]


def test_no_fringe_and_no_blade_are_input_errors():
    washed = render_stopped_front(0.04, coherence_gap_m=1e-8, rows=40, rng=1)
    with pytest.raises(InputError) as info:
        measure_unbonded(washed.image, mm_per_px=PX_MM, tb=TB)
    assert info.value.field == "fringe"
    sf = render_stopped_front(0.04, rows=40, rng=1)
    j_blade = int(sf.x_blade_m / sf.px_m)
    with pytest.raises(InputError) as info:
        measure_unbonded(sf.image[:, : j_blade - 20], mm_per_px=PX_MM, tb=TB)
    assert info.value.field == "blade"
    with pytest.raises(InputError):
        measure_unbonded(np.zeros((10, 100)), mm_per_px=PX_MM, tb=TB)
    with pytest.raises(InputError):
        measure_unbonded(sf.image, mm_per_px=0.0, tb=TB)
    with pytest.raises(InputError):
        measure_unbonded(sf.image, mm_per_px=PX_MM, tb=TB, blade_side="top")
    with pytest.raises(InputError):
        render_stopped_front(-0.01)


def test_read_image_and_annotation(tmp_path):
    sf = render_stopped_front(0.03, rows=40, bit_depth=8, rng=3)
    path = tmp_path / "front.tif"
    tifffile.imwrite(path, sf.image)
    img = read_image(path)
    assert img.dtype == np.uint8 and img.shape == sf.image.shape
    r = measure_unbonded(img, mm_per_px=PX_MM, tb=TB)
    png = annotate_unbonded(img, r, tmp_path / "out" / "front_lc.png")
    assert png.is_file() and png.read_bytes()[:4] == b"\x89PNG"
    assert not list((tmp_path / "out").glob(".tmp_*"))
    with pytest.raises(InputError):
        read_image(tmp_path / "missing.tif")
    (tmp_path / "junk.png").write_bytes(b"not an image")
    with pytest.raises(InputError):
        read_image(tmp_path / "junk.png")


def test_cli_lc(tmp_path):
    L = 0.045
    sf = render_stopped_front(L, rows=60, noise_rel=0.02, rng=4)
    path = tmp_path / "stopped.tif"
    tifffile.imwrite(path, sf.image)
    before = path.read_bytes()
    res = CliRunner().invoke(app, ["lc", str(path), "--mm-per-px", "0.05", "--tb", "310e-6",
                                   "--b-mm", "1.0", "--json", "--out", str(tmp_path / "o")])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    for key in ("Lc_m", "a_m", "b_m", "L_m", "L_u_m", "energy_J_m2", "energy_u_J_m2",
                "lines"):
        assert key in out
    assert abs(out["L_m"] - L) < TOL_L
    assert out["energy_J_m2"] == pytest.approx(adhesion_energy(out["L_m"], TB), rel=1e-12)
    assert (tmp_path / "o" / "stopped_lc.png").is_file()
    assert (tmp_path / "o" / "stopped_lc_lines.csv").is_file()
    assert path.read_bytes() == before


def test_cli_lc_bad_input_one_line(tmp_path):
    washed = render_stopped_front(0.04, coherence_gap_m=1e-8, rows=30, rng=1)
    path = tmp_path / "washed.tif"
    tifffile.imwrite(path, washed.image)
    for args in (["lc", str(path), "--mm-per-px", "0.05", "--tb", "310e-6"],
                 ["lc", str(tmp_path / "nope.tif"), "--mm-per-px", "0.05", "--tb", "310e-6"]):
        res = CliRunner().invoke(app, [*args, "--json"])
        assert res.exit_code == 2
        lines = res.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: ")
