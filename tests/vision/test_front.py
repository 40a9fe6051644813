"""Sub-pixel front locator on one profile / one frame (bondlab.vision.front)."""

import numpy as np
import pytest
from scipy.special import erf

from bondlab.errors import InputError
from bondlab.synth import WaveSpec, front_positions_m, render_wave_frame
from bondlab.vision import FRONT_METHODS, front_contour, front_position, line_profile


def bump(x, x0, sigma):
    """Gaussian dip shape, computed only where it does not underflow."""
    z = np.clip((x - x0) / sigma, -30.0, 30.0)
    return np.exp(-0.5 * z * z)


def edge_profile(x0, n=300, bright=1000.0, dark=450.0, width=1.2, fringes=0.0, period=9.0):
    """Blurred step bright → dark at x0, with optional fringes ahead (decaying cosine)."""
    x = np.arange(n, dtype=float)
    p = dark + (bright - dark) * 0.5 * (1.0 - erf((x - x0) / (np.sqrt(2) * width)))
    ahead = np.clip(x - x0, 0.0, None)
    p += fringes * (bright - dark) * np.where(
        x > x0, np.sin(np.pi * ahead / period) ** 2 * np.exp(-np.minimum(ahead, 600.0) / 60.0), 0.0)
    return p


def test_line_profile_is_band_mean_and_clipped():
    img = np.arange(60, dtype=np.uint16).reshape(6, 10)
    assert np.allclose(line_profile(img, 2, 3), img[1:4].mean(axis=0))
    assert np.allclose(line_profile(img, 0, 3), img[0:3].mean(axis=0))   # clipped at the top
    assert np.allclose(line_profile(img, 5, 4), img[2:6].mean(axis=0))   # and at the bottom
    assert line_profile(img, 3, 1).dtype == np.float64
    with pytest.raises(InputError):
        line_profile(np.zeros((2, 3, 4)), 1)


@pytest.mark.parametrize("method", FRONT_METHODS)
@pytest.mark.parametrize("frac", [0.0, 0.25, 0.5, 0.75])
def test_subpixel_on_symmetric_edge(method, frac):
    x0 = 120.0 + frac
    fp = front_position(edge_profile(x0), method=method)
    assert abs(fp.x_px - x0) < 0.05
    assert fp.found and 0.5 < fp.quality < 0.6 and fp.step > 500


def test_noise_scatter_below_a_tenth_of_a_pixel(rng):
    errors = []
    for _ in range(40):
        x0 = rng.uniform(80, 200)
        p = edge_profile(x0) + rng.normal(0, 20.0, 300)   # 2 % of the bonded level
        errors.append(front_position(p).x_px - x0)
    assert np.std(errors) < 0.1 and abs(np.mean(errors)) < 0.05


def test_fringes_ahead_are_not_the_front():
    # strong fringes ahead (contrast as large as the edge): the front is the first fall
    # with the bonded plateau behind it
    a = front_position(edge_profile(100.3, fringes=1.0, period=14.0)).x_px
    b = front_position(edge_profile(103.67, fringes=1.0, period=14.0)).x_px
    assert abs(a - 100.3) < 2.0                       # not a fringe, 7+ px ahead
    assert abs((b - a) - 3.37) < 0.05                 # the fringe offset is constant


def test_bubble_behind_the_front_is_skipped():
    p = edge_profile(180.0)
    x = np.arange(p.size)
    p -= 400.0 * bump(x, 120.0, 3.0)   # dark particle bubble behind
    assert abs(front_position(p).x_px - 180.0) < 0.1


def test_prior_prefers_the_expected_fall():
    p = edge_profile(180.0)
    x = np.arange(p.size)
    p -= 400.0 * bump(x, 170.0, 4.0)   # bubble just behind the front
    near = front_position(p, search_px=(150, 220), expect_px=181.0, expect_tol_px=6.0)
    assert abs(near.x_px - 180.0) < 1.0            # the bubble biases it a little
    window = front_position(edge_profile(180.0), search_px=(10, 150))
    assert not window.found


@pytest.mark.parametrize("profile", [
    np.full(200, 900.0),                                  # flat: all bonded
    900.0 - 0.4 * np.arange(200.0),                       # vignetting ramp, no front
])
def test_no_front(profile, rng):
    fp = front_position(profile + rng.normal(0, 5.0, 200))
    assert not fp.found and fp.quality == 0.0


def test_bad_arguments():
    with pytest.raises(InputError):
        front_position(np.zeros(50), method="canny")
    with pytest.raises(InputError):
        front_position(np.zeros(50), sigma_px=0.0)
    with pytest.raises(InputError):
        front_position(np.zeros((5, 5)))
    with pytest.raises(InputError):
        front_contour(np.zeros(5))
    with pytest.raises(InputError):
        front_contour(np.zeros((5, 50)), rows=(3, 9))


@pytest.mark.parametrize("bit_depth", [8, 16])
def test_rendered_frames_constant_offset(bit_depth):
    """On IR renders, the edge is a constant distance ahead of the contact line."""
    spec = WaveSpec(shape=(80, 320), velocity_m_s=0.02, x0_m=4e-3, supersample=2,
                    noise_rel=0.02, bit_depth=bit_depth)
    errors = []
    for k, t in enumerate(np.linspace(0.0, 1.0, 12)):
        img = render_wave_frame(spec, t, rng=np.random.default_rng(k))
        assert img.dtype == (np.uint8 if bit_depth == 8 else np.uint16)
        truth = front_positions_m(spec, t, [40])[0] * spec.px_per_m_x
        errors.append(front_position(line_profile(img, 40, 9)).x_px - truth)
    errors = np.array(errors)
    assert 0.0 < errors.mean() < 2.0                  # intensity edge ahead of contact line
    assert np.sqrt(np.mean((errors - errors.mean()) ** 2)) < 0.1


def test_contour_follows_a_tilted_curved_front():
    spec = WaveSpec(shape=(120, 320), x0_m=15e-3, tilt_rad=np.deg2rad(3.0), bow_m=0.5e-3,
                    supersample=2, noise_rel=0.02)
    img = render_wave_frame(spec, 0.0)
    top, bottom = spec.beam_edges
    rows = np.arange(top, bottom)
    contour = front_contour(img, rows=(top, bottom))
    truth = front_positions_m(spec, 0.0, rows) * spec.px_per_m_x
    inner = slice(4, -4)                      # rows blurred with the off-beam background
    err = contour[inner] - truth[inner]
    assert np.all(np.isfinite(err))
    assert np.sqrt(np.mean((err - err.mean()) ** 2)) < 0.5
    # a per-row window narrows the search, NaN where it holds no front
    narrow = front_contour(img, rows=(top, bottom), search_px=(5.0, 40.0))
    assert np.all(np.isnan(narrow))
