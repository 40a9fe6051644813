"""IR transmission and the gap-image renderer against docs/physics.md §1 closed forms."""

import inspect
import math

import numpy as np
import pytest

from bondlab.errors import InputError
from bondlab.synth import finesse_coefficient, quantize, render_gap_image, transmission
from bondlab.synth.render import BACKGROUND_LEVEL, BONDED_FRACTION, OPAQUE_LEVEL

LAMBDA = 1.1e-6
F = 4 * 0.31 / (1 - 0.31) ** 2


def test_finesse_coefficient():
    assert finesse_coefficient(0.31) == pytest.approx(F, rel=1e-15)
    assert F == pytest.approx(2.6045, abs=1e-4)
    with pytest.raises(InputError, match="reflectance"):
        finesse_coefficient(1.0)


def test_coherent_transmission_closed_form():
    gap = np.linspace(0, 3e-6, 2001)
    expected = 1 / (1 + F * np.sin(2 * np.pi * gap / LAMBDA) ** 2)
    np.testing.assert_allclose(transmission(gap, coherence_gap_m=math.inf), expected,
                               rtol=1e-14)


def test_bonded_bright_first_dark_fringe_at_quarter_wave():
    assert float(transmission(0.0)) == 1.0
    gap = np.linspace(0, LAMBDA / 2, 100001)
    t = transmission(gap)
    assert gap[np.argmin(t)] == pytest.approx(LAMBDA / 4, rel=5e-4)  # envelope shift
    assert t.min() == pytest.approx(1 / (1 + F), rel=1e-3)
    # one fringe period is λ/2 of gap: T(g + λ/2) ≈ T(g) for small gaps
    g = np.linspace(0, 0.5e-6, 50)
    np.testing.assert_allclose(transmission(g + LAMBDA / 2), transmission(g), atol=2e-3)


def test_fringe_contrast_fades_with_gap():
    def swing(g0):  # peak-to-peak transmission over one fringe period
        g = np.linspace(g0, g0 + LAMBDA / 2, 2001)
        t = transmission(g, coherence_gap_m=20e-6)
        return t.max() - t.min()

    c = [swing(g0) for g0 in (0.0, 10e-6, 20e-6, 40e-6)]
    assert c[0] > c[1] > c[2] > c[3]
    coherent = 1 - 1 / (1 + F)
    assert c[0] == pytest.approx(coherent, rel=1e-3)
    assert c[1] == pytest.approx(coherent * math.exp(-0.25), rel=0.02)
    assert c[2] == pytest.approx(coherent * math.exp(-1), rel=0.03)
    assert c[3] < 0.05 * coherent
    far = transmission(np.array([1e-3]))
    assert float(far[0]) == pytest.approx(1 / math.sqrt(1 + F), rel=1e-12)


def test_transmission_refuses_bad_gaps():
    with pytest.raises(InputError, match="gap_m"):
        transmission(np.array([0.0, -1e-9]))
    with pytest.raises(InputError, match="gap_m"):
        transmission(np.array([np.nan]))


def test_required_signature_is_stable():
    params = inspect.signature(render_gap_image).parameters
    expected = {
        "wavelength_m": 1.1e-6, "reflectance": 0.31, "coherence_gap_m": 20e-6,
        "bit_depth": 16, "noise_rel": 0.01, "blur_px": 1.0, "illumination": None,
        "opaque_mask": None, "outside_mask": None, "rng": None,
    }
    assert next(iter(params)) == "gap_m"
    for name, default in expected.items():
        assert params[name].kind is inspect.Parameter.KEYWORD_ONLY
        assert params[name].default == default


@pytest.mark.parametrize(("bit_depth", "dtype", "full"),
                         [(8, np.uint8, 255), (12, np.uint16, 4095), (16, np.uint16, 65535)])
def test_bit_depths_and_levels(bit_depth, dtype, full):
    gap = np.zeros((20, 40))
    gap[:, 20:] = LAMBDA / 4
    opaque = np.zeros_like(gap, dtype=bool)
    opaque[:, 35:] = True
    outside = np.zeros_like(gap, dtype=bool)
    outside[:3] = True
    img = render_gap_image(gap, bit_depth=bit_depth, noise_rel=0.0, blur_px=0.0,
                           opaque_mask=opaque, outside_mask=outside)
    assert img.dtype == dtype and img.shape == gap.shape
    assert int(img.max()) <= full
    scale = BONDED_FRACTION * full
    assert int(img[10, 5]) == round(scale)
    assert abs(int(img[10, 25]) - scale * float(transmission(LAMBDA / 4))) <= 0.5
    assert int(img[10, 38]) == round(OPAQUE_LEVEL * scale)
    assert int(img[1, 5]) == round(BACKGROUND_LEVEL * scale)


def test_noise_blur_illumination_and_determinism(rng):
    gap = np.zeros((64, 64))
    a = render_gap_image(gap, noise_rel=0.02, rng=5)
    b = render_gap_image(gap, noise_rel=0.02, rng=5)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(render_gap_image(gap), render_gap_image(gap))
    scale = BONDED_FRACTION * 65535
    assert np.std(a.astype(float)) / scale == pytest.approx(0.02, rel=0.05)
    lit = render_gap_image(gap, noise_rel=0.0, illumination=np.full((64, 64), 0.5))
    assert int(lit[30, 30]) == round(0.5 * scale)
    edge = np.zeros((8, 64))
    edge[:, 32:] = LAMBDA / 4
    sharp = render_gap_image(edge, noise_rel=0.0, blur_px=0.0).astype(float)
    soft = render_gap_image(edge, noise_rel=0.0, blur_px=2.0).astype(float)
    assert np.abs(np.diff(soft[4])).max() < 0.5 * np.abs(np.diff(sharp[4])).max()
    assert render_gap_image(gap, rng=rng).dtype == np.uint16


def test_supersample_averages_transmission():
    fine = np.zeros((8, 12))
    fine[:, 1::2] = LAMBDA / 4  # alternate bright/dark sub-pixels
    img = render_gap_image(fine, noise_rel=0.0, blur_px=0.0, supersample=2)
    assert img.shape == (4, 6)
    expected = 0.5 * (1 + float(transmission(LAMBDA / 4))) * BONDED_FRACTION * 65535
    assert abs(int(img[0, 0]) - expected) <= 0.5
    with pytest.raises(InputError, match="supersample"):
        render_gap_image(np.zeros((5, 5)), supersample=2)


@pytest.mark.parametrize(("kwargs", "field"), [
    ({"bit_depth": 10}, "bit_depth"),
    ({"blur_px": -1.0}, "blur_px"),
    ({"noise_rel": -0.1}, "noise_rel"),
    ({"opaque_mask": np.zeros((2, 2), bool)}, "opaque_mask"),
])
def test_render_refuses_bad_options(kwargs, field):
    with pytest.raises(InputError, match=field):
        render_gap_image(np.zeros((4, 4)), **kwargs)
    with pytest.raises(InputError, match="2D"):
        render_gap_image(np.zeros(4))


def test_quantize_clips():
    out = quantize(np.array([[-1.0, 0.5, 5.0]]), bit_depth=12, noise_rel=0.0)
    assert out.tolist() == [[0, round(0.5 * BONDED_FRACTION * 4095), 4095]]
