"""The contact point of measure_unbonded is unbiased (issue 15): locator bias and blur.

The truth is the rendered stopped front's (bondlab.synth.blade); every case is seeded.
"""

import numpy as np
import pytest

from bondlab.errors import InputError
from bondlab.synth.blade import render_stopped_front
from bondlab.vision._unbonded.combine import combine_lines
from bondlab.vision._unbonded.edge import edge_variance, edge_variance_u
from bondlab.vision.unbonded import measure_unbonded

TB = 310e-6


@pytest.mark.parametrize(("px_mm", "L"), [(0.05, 0.03), (0.05, 0.045), (0.1, 0.045)])
def test_noise_free_L_is_unbiased_to_0p02_px(px_mm, L):
    # before the forward-model correction: −0.05, −0.017 and −0.07 px (0.12 px at the
    # 0.1 mm bench's L); the chirp of the fringes dragged the vertices to the contact point
    sf = render_stopped_front(L, tb_m=TB, mm_per_px=px_mm, rows=40, noise_rel=0.0,
                              supersample=2)
    r = measure_unbonded(sf.image, mm_per_px=px_mm, tb=TB, b=1e-3, b_u=0.0)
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
    assert edge_variance(p, int(np.floor(x_edge)), x_edge) == pytest.approx(
        blur**2 + 1.0 / 12.0, abs=0.01)


def test_pulls_of_L_are_centred_at_4_percent_noise():
    # 24 seeded fronts, L 20–50 mm, the bench's "noise 4 %" condition (mean pull was −0.75;
    # with u from the known pixel noise and the blade level's own noise: std 1.00, 92 %)
    rng = np.random.default_rng(15)
    pulls = []
    for _ in range(24):
        L = float(rng.uniform(0.02, 0.05))
        sf = render_stopped_front(L, tb_m=TB, rows=60, supersample=2, noise_rel=0.04,
                                  rng=int(rng.integers(1 << 31)))
        r = measure_unbonded(sf.image, mm_per_px=0.05, tb=TB, b=1e-3, b_u=0.0)
        pulls.append((r.L - L) / r.L_u)
    pulls = np.array(pulls)
    assert abs(np.median(pulls)) < 0.4
    assert np.mean(np.abs(pulls) < 2.0) >= 0.85
    assert 0.75 < np.std(pulls, ddof=1) < 1.3


def test_unresolved_fringes_are_refused_not_misread():
    # 0.1 mm pixels, L = 20.7 mm: first half period 2 px; the sequence found was the beat
    # with the pixel grid and L came out 1.7 mm short at a pull of −11
    sf = render_stopped_front(0.0207, tb_m=TB, mm_per_px=0.1, rows=60, supersample=2,
                              noise_rel=0.01, rng=3)
    with pytest.raises(InputError, match="too coarse"):
        measure_unbonded(sf.image, mm_per_px=0.1, tb=TB, b=1e-3)


def test_blur_variance_uncertainty_matches_its_scatter():
    # u(σ²) propagated from the pixel noise against the scatter of σ² over 300 noisy edges
    # (linear: at u ~ 1 px² the clip of σ² at 0 narrows the scatter)
    sf = render_stopped_front(0.03, tb_m=TB, rows=8, noise_rel=0.0)
    clean = sf.image[4].astype(float)
    x_edge = sf.x_blade_m / sf.px_m
    j = int(np.floor(x_edge))
    sigma = 0.003 * float(clean.max())  # the band average of the bench: u ≈ 0.3 px²
    rng = np.random.default_rng(4)
    noisy = [clean + sigma * rng.standard_normal(clean.size) for _ in range(300)]
    spread = np.std([edge_variance(p, j, x_edge) for p in noisy], ddof=1)
    assert edge_variance_u(clean, j, x_edge, sigma, 0.0) == pytest.approx(spread, rel=0.15)


def test_lines_combined_as_the_mean_with_a_bow_not_taken_as_scatter():
    u = np.full(3, 1.0)
    bow = np.array([210.0, 0.25, 240.0])  # band means of (y − y₀)², outer lines asymmetric
    # agreeing lines: the uncertainty of the mean, √3/3
    assert combine_lines(np.array([0.5, -0.3, 0.1]), u, bow)[1] == pytest.approx(
        1 / np.sqrt(3))
    # a bow 70 u deep, L linear in (y − y₀)²: the lines differ for real, u is not scaled
    L = 5.0 + 0.3 * bow
    assert combine_lines(L, u, bow) == pytest.approx((L.mean(), 1 / np.sqrt(3)))
    # one line off by 10 u with no bow to explain it: scaled by √(χ²/dof) about the mean
    L = np.array([0.0, 0.0, 10.0])
    chi2 = float(np.sum((L - L.mean()) ** 2))
    assert combine_lines(L, u, np.array([100.0, 0.0, 100.0]))[1] == pytest.approx(
        np.sqrt(chi2 / 2) / np.sqrt(3))


def test_pulls_of_L_on_bowed_fronts_are_not_collapsed():
    # sag 0.3 mm: the lines differ by ~70 µm at u ~2 µm; taking that shape as scatter made
    # L_u 20 × too large (pull std 0.05). Truth: the band average per line, averaged.
    rng = np.random.default_rng(16)
    pulls = []
    for _ in range(24):
        L = float(rng.uniform(0.02, 0.05))
        sf = render_stopped_front(L, tb_m=TB, rows=60, supersample=2, front_sag_m=0.3e-3,
                                  rng=int(rng.integers(1 << 31)))
        r = measure_unbonded(sf.image, mm_per_px=0.05, tb=TB, b=1e-3, b_u=0.0)
        truth = np.mean([sf.L_m[yc - 5:yc + 6].mean() for yc in (15, 30, 45)])
        pulls.append((r.L - truth) / r.L_u)
    assert 0.6 < np.std(pulls, ddof=1) < 1.4
    assert np.mean(np.abs(pulls) < 2.0) >= 0.85
