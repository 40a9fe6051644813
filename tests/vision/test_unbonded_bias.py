"""The contact point of measure_unbonded is unbiased (issue 15): locator bias and blur.

The truth is the rendered stopped front's (bondlab.synth.blade); every case is seeded.
"""

import numpy as np
import pytest

from bondlab.errors import InputError
from bondlab.synth.blade import render_stopped_front
from bondlab.vision.unbonded import _edge_variance, measure_unbonded

TB = 310e-6


@pytest.mark.parametrize(("px_mm", "L"), [(0.05, 0.03), (0.05, 0.045), (0.1, 0.045)])
def test_noise_free_L_is_unbiased_to_0p02_px(px_mm, L):
    # before the forward-model correction: −0.05, −0.017 and −0.07 px (0.12 px at the
    # 0.1 mm bench's L); the chirp of the fringes dragged the vertices to the contact point
    sf = render_stopped_front(L, tb_m=TB, px_mm=px_mm, rows=40, noise_rel=0.0,
                              supersample=2)
    r = measure_unbonded(sf.image, px_mm=px_mm, tb=TB, b_mm=1.0, b_u_mm=0.0)
    px = px_mm * 1e-3
    assert abs(r.L - L) / px < 0.02
    assert abs(r.Lc - float(sf.Lc_m[20])) / px < 0.02


@pytest.mark.parametrize("blur", [0.0, 0.7, 1.0, 1.5])
def test_blur_variance_from_the_edge_with_its_phase(blur):
    # fringes are smoothed by the optical blur σ² plus the pixel box's 1/12; the edge's
    # first difference carries its sub-pixel phase f (1 − f) instead of that 1/12 (its
    # ±6 px window cuts the tails of a blur ≥ 2 px: 2 % low at 2 px)
    sf = render_stopped_front(0.03, tb_m=TB, rows=8, noise_rel=0.0, blur_px=blur)
    p = sf.image[4].astype(float)
    x_edge = sf.x_blade_m / sf.px_m
    assert _edge_variance(p, int(np.floor(x_edge)), x_edge) == pytest.approx(
        blur**2 + 1.0 / 12.0, abs=0.01)


def test_pulls_of_L_are_centred_at_4_percent_noise():
    # 24 seeded fronts, L 20–50 mm, the bench's "noise 4 %" condition (mean pull was −0.75)
    rng = np.random.default_rng(15)
    pulls = []
    for _ in range(24):
        L = float(rng.uniform(0.02, 0.05))
        sf = render_stopped_front(L, tb_m=TB, rows=60, supersample=2, noise_rel=0.04,
                                  rng=int(rng.integers(1 << 31)))
        r = measure_unbonded(sf.image, px_mm=0.05, tb=TB, b_mm=1.0, b_u_mm=0.0)
        pulls.append((r.L - L) / r.L_u)
    pulls = np.array(pulls)
    assert abs(np.median(pulls)) < 0.4
    assert np.mean(np.abs(pulls) < 2.0) >= 0.8
    assert 0.6 < np.std(pulls, ddof=1) < 1.6


def test_unresolved_fringes_are_refused_not_misread():
    # 0.1 mm pixels, L = 20.7 mm: first half period 2 px; the sequence found was the beat
    # with the pixel grid and L came out 1.7 mm short at a pull of −11
    sf = render_stopped_front(0.0207, tb_m=TB, px_mm=0.1, rows=60, supersample=2,
                              noise_rel=0.01, rng=3)
    with pytest.raises(InputError, match="too coarse"):
        measure_unbonded(sf.image, px_mm=0.1, tb=TB, b_mm=1.0)
