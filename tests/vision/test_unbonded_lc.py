"""Lc and the combination of lines in bondlab.vision.unbonded (its _unbonded.combine): a
bowed front's band average, the Birge scale only where the lines disagree, the first
fringe's shared curvature."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from bondlab.synth.blade import render_stopped_front
from bondlab.vision import measure_unbonded
from bondlab.vision._unbonded.combine import combine_lines, first_fringe_u

PX_MM = 0.05


@pytest.mark.parametrize("L", [0.025, 0.045])
def test_bowed_front_band_average_leaves_no_fringe_bias(L):
    # noise-free front bowed by 0.3 mm (6 px at the edge rows): each band of 11 rows
    # averages fringes displaced by up to 2 px, which moved the averaged first dark fringe
    # by +0.04–0.075 px on the outer bands (0.8 u of the 3-line Lc). Now the locator's model
    # averages the same rows: within 0.015 px of the band's mean Lc and L.
    sf = render_stopped_front(L, mm_per_px=PX_MM, rows=60, supersample=2, noise_rel=0.0,
                              front_sag_m=0.3e-3)
    res = measure_unbonded(sf.image, mm_per_px=PX_MM, tb=310e-6, b=1e-3, b_u=0.0)
    for i, yc in enumerate((15, 30, 45)):
        row = res.lines.iloc[i]
        for key, truth in (("Lc_m", sf.Lc_m), ("L_m", sf.L_m)):
            err_px = (row[key] - np.mean(truth[yc - 5:yc + 6])) / (PX_MM * 1e-3)
            assert abs(err_px) < 0.015, (key, i, err_px)


def test_straight_front_is_measured_once():
    # no bow found: the band model is the single-row one (same result as before)
    sf = render_stopped_front(0.035, mm_per_px=PX_MM, rows=60, supersample=2, noise_rel=0.0)
    res = measure_unbonded(sf.image, mm_per_px=PX_MM, tb=310e-6, b=1e-3, b_u=0.0)
    err_px = (res.lines["Lc_m"].to_numpy() - sf.Lc_m[30]) / (PX_MM * 1e-3)
    assert np.all(np.abs(err_px) < 0.005)


def test_birge_scale_only_where_the_lines_disagree():
    u = np.ones(3)
    flat = np.zeros(3)
    # χ² = 4.5 on 2 dof (probability 0.11): no evidence against the lines' u, the mean's
    # u is unscaled (the old max(χ²/dof, 1) widened it by 1.5)
    v = 1.5 * np.array([-1.0, 0.0, 1.0])
    assert combine_lines(v, u, flat) == pytest.approx((0.0, math.sqrt(3) / 3), rel=1e-12)
    # χ² = 8 (probability 0.018): scaled by √(χ²/2) = 2
    v = 2.0 * np.array([-1.0, 0.0, 1.0])
    assert combine_lines(v, u, flat)[1] == pytest.approx(2 * math.sqrt(3) / 3, rel=1e-12)


def test_first_fringe_u_uses_the_lines_mean_curvature():
    base = {"u_fringe_scale": 1.0, "u_blur_fringe": 0.0}
    ms = [SimpleNamespace(**base, u_fringe_noise=0.2 / c, c2_fringe=-c) for c in (0.8, 1.0, 1.2)]
    # u ∝ 1/|c₂|: with the mean |c₂| = 1 every line gets 0.2
    assert first_fringe_u(ms) == pytest.approx([0.2, 0.2, 0.2], rel=1e-12)
    ms[1] = SimpleNamespace(**{**vars(ms[1]), "u_blur_fringe": 0.15, "u_fringe_scale": 2.0})
    assert first_fringe_u(ms)[1] == pytest.approx(math.hypot(0.4, 0.15), rel=1e-12)
