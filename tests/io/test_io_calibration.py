"""Pixel calibration: disk ellipse fit on rendered disks, manual scale, bad inputs."""

import json
from pathlib import Path

import numpy as np
import pytest
import tifffile

from bondlab.errors import InputError
from bondlab.io import Calibration, calibrate_disk, calibrate_disk_file, manual_calibration
from bondlab.synth import render_disk

FIXTURES = Path(__file__).resolve().parents[2] / "fixtures"


@pytest.mark.parametrize("bit_depth", [8, 12, 16])
@pytest.mark.parametrize(("blur_px", "noise_rel"), [(1.0, 0.01), (2.5, 0.03)])
def test_disk_within_0p2_percent_both_axes(rng, bit_depth, blur_px, noise_rel):
    for _ in range(2):
        px_x, px_y = rng.uniform(8.0, 20.0), rng.uniform(8.0, 20.0)
        diameter_mm = rng.uniform(12.0, 18.0)
        rows = int(diameter_mm * px_y) + 60
        cols = int(diameter_mm * px_x) + 60
        center = (cols / 2 + rng.uniform(-10, 10), rows / 2 + rng.uniform(-10, 10))
        image = render_disk((rows, cols), diameter_mm, px_x, px_y, center_px=center,
                            blur_px=blur_px, noise_rel=noise_rel, bit_depth=bit_depth,
                            rng=rng)
        cal = calibrate_disk(image, diameter_mm, source="disk.tif")
        assert cal.px_per_mm_x == pytest.approx(px_x, rel=2e-3)
        assert cal.px_per_mm_y == pytest.approx(px_y, rel=2e-3)
        assert cal.method == "disk-ellipse" and cal.source == "disk.tif"
        # the stated uncertainty covers the actual error (within 4 u)
        assert abs(cal.px_per_mm_x - px_x) < 4 * cal.u_x
        assert abs(cal.px_per_mm_y - px_y) < 4 * cal.u_y
        np.testing.assert_allclose(cal.details["center_px"], center, atol=0.1)


def test_bright_disk_on_dark_background(rng):
    image = render_disk((220, 220), 10.0, 16.0, 15.0, disk_level=0.9, background_level=0.1,
                        rng=rng)
    cal = calibrate_disk(image, 10.0)
    assert cal.px_per_mm_x == pytest.approx(16.0, rel=2e-3)
    assert cal.px_per_mm_y == pytest.approx(15.0, rel=2e-3)


def test_diameter_uncertainty_propagates(rng):
    image = render_disk((200, 200), 10.0, 15.0, rng=rng)
    cal = calibrate_disk(image, 10.0, u_diameter_mm=0.01)
    assert cal.u_x / cal.px_per_mm_x == pytest.approx(1e-3, rel=0.05)
    assert cal.u_y / cal.px_per_mm_y == pytest.approx(1e-3, rel=0.05)


def test_fixture_and_file(tmp_path):
    spec = json.loads((FIXTURES / "disk.json").read_text())
    cal = calibrate_disk_file(FIXTURES / "disk.tif", spec["diameter_mm"])
    assert cal.px_per_mm_x == pytest.approx(spec["px_per_mm_x"], rel=2e-3)
    assert cal.px_per_mm_y == pytest.approx(spec["px_per_mm_y"], rel=2e-3)
    assert cal.source.endswith("disk.tif")
    round_trip = Calibration.from_dict(json.loads(json.dumps(cal.to_dict())))
    assert round_trip == cal


def test_manual_calibration():
    cal = manual_calibration(12.5, u_x=0.05, source="--mm-per-px")
    assert (cal.px_per_mm_x, cal.px_per_mm_y, cal.u_x, cal.u_y) == (12.5, 12.5, 0.05, 0.05)
    assert cal.to_dict()["method"] == "manual"
    assert cal.m_per_px_x == pytest.approx(8e-5, rel=1e-12)
    cal = manual_calibration(10.0, 11.0, u_x=0.1, u_y=0.2)
    assert (cal.px_per_mm_y, cal.u_y) == (11.0, 0.2)
    with pytest.raises(InputError, match="--mm-per-px: px_per_mm_x: expected a positive"):
        manual_calibration(0.0, source="--mm-per-px")
    with pytest.raises(InputError, match="u_x"):
        manual_calibration(10.0, u_x=-1.0)


def test_bad_calibration_images(tmp_path):
    with pytest.raises(InputError, match="2D grayscale"):
        calibrate_disk(np.zeros((4, 4, 3)), 10.0)
    with pytest.raises(InputError, match="contrast"):
        calibrate_disk(np.zeros((40, 40)), 10.0)
    with pytest.raises(InputError, match="diameter_mm"):
        calibrate_disk(np.zeros((40, 40)), -1.0)
    cut = np.ones((80, 80))
    cut[:, :40] = 0.0  # a half plane touching the border: no disk
    with pytest.raises(InputError, match="disk fully inside"):
        calibrate_disk(cut, 10.0, source="half.tif")
    path = tmp_path / "broken.tif"
    path.write_bytes(b"II*\x00garbage")
    with pytest.raises(InputError, match=r"broken\.tif"):
        calibrate_disk_file(path, 10.0)
    tifffile.imwrite(tmp_path / "ok.tif", render_disk((100, 100), 5.0, 12.0, rng=0))
    cal = calibrate_disk_file(tmp_path / "ok.tif", 5.0)
    assert cal.px_per_mm_x == pytest.approx(12.0, rel=2e-3)


def test_blurred_disk_is_not_biased_small():
    # the demo campaign's disk: 8 mm at 5 px/mm (r = 20 px), blur 1.5 px. The half-level
    # contour of a blurred circle lies σ²/(2r) = 0.056 px inside it (−0.28 % on the scale)
    # before the curvature correction; after it, within the 0.005 px systematic (0.025 %)
    errors = []
    for seed in range(6):
        center = (32 - 0.37 + 0.13 * seed, 32 + 0.21 - 0.07 * seed)
        image = render_disk((64, 64), 8.0, 5.0, center_px=center, blur_px=1.5, rng=seed)
        cal = calibrate_disk(image, 8.0)
        errors.append(cal.px_per_mm_x / 5.0 - 1.0)
        assert cal.details["curvature_shift_px"][0] == pytest.approx(1.53**2 / 40, rel=0.05)
    assert abs(np.mean(errors)) < 2.5e-4
    assert cal.u_x / cal.px_per_mm_x < 5e-4          # not the 0.10 % the bias needed before


def test_disk_scale_pulls_over_diameters_blurs_and_seeds():
    # pulls (px_mm − true)/u on 36 rendered disks, r = 20 and 40 px, blur 0.5–2.5 px,
    # noise 2 %, 12-bit, unequal x/y scales: calibrated within the spread of 36 draws
    rng = np.random.default_rng(5)
    pulls = []
    for radius_px in (20, 40):
        for blur in (0.5, 1.5, 2.5):
            for _ in range(3):
                px_x, px_y = rng.uniform(4.5, 5.5), rng.uniform(4.5, 5.5)
                diameter = 2 * radius_px / 5.0
                shape = (int(diameter * px_y) + 30, int(diameter * px_x) + 30)
                center = (shape[1] / 2 + rng.uniform(-3, 3), shape[0] / 2 + rng.uniform(-3, 3))
                image = render_disk(shape, diameter, px_x, px_y, center_px=center,
                                    blur_px=blur, noise_rel=0.02, bit_depth=12, rng=rng)
                cal = calibrate_disk(image, diameter)
                pulls += [(cal.px_per_mm_x - px_x) / cal.u_x, (cal.px_per_mm_y - px_y) / cal.u_y]
    pulls = np.array(pulls)
    assert abs(pulls.mean()) < 0.5
    assert 0.5 < pulls.std(ddof=1) < 1.3
    assert np.mean(np.abs(pulls) > 2.0) <= 0.1
