"""The tracker's velocity uncertainty terms (bondlab.vision.track): the pixel-locking term
takes only the smooth part of the residuals, and the lines share one measured ρ."""

import math

import numpy as np

from bondlab.synth import WaveSpec, render_frames
from bondlab.vision import front_velocity, track_fronts
from bondlab.vision.track import _pixel_locking_u, _smooth_rms

M_PER_PX = 1e-4            # 10 px/mm
T = np.arange(24) / 12.0   # 2 s at 12 fps


def _white_slope_u(sigma_px):
    return sigma_px * M_PER_PX / math.sqrt(float(np.sum((T - T.mean()) ** 2)))


def test_pixel_locking_term_ignores_white_noise():
    # 5.000 px per frame (the phase never moves) and 4 % noise's 0.05 px of white position
    # noise: the fit's own u counts that noise; the term took it whole (√2 rms / T, twice
    # the white u) and now takes the smooth part only
    rng = np.random.default_rng(3)
    ratios = []
    for _ in range(200):
        x = (40.0 + 60.0 * T + 0.05 * rng.standard_normal(T.size)) * M_PER_PX
        ratios.append(_pixel_locking_u(x, M_PER_PX, T) / _white_slope_u(0.05))
    old = math.sqrt(2.0) * 0.05 * math.sqrt(21 / 24) / (T[-1] - T[0]) / 0.05 \
        * math.sqrt(float(np.sum((T - T.mean()) ** 2)))
    assert old > 1.9                       # what the old term gave, in white u's
    assert np.mean(ratios) < 0.5           # measured 0.37
    assert np.median(ratios) < 0.35        # measured 0.25


def test_pixel_locking_term_keeps_a_smooth_locator_error():
    # a sub-pixel bias b(φ) = 0.03 sin(2π φ) px while the phase creeps 0.6 px over the
    # window, and little noise (0.002 px): the residuals are smooth and nearly all count
    # (the white part taken off is the noise's, plus the bias's own frame-to-frame steps)
    rng = np.random.default_rng(4)
    phase = 0.2 + 0.6 * T / T[-1]
    bias = 0.03 * np.sin(2 * np.pi * phase)
    x = (40.0 + 5.0 * np.arange(T.size) + 0.025 * T / T[-1] + bias
         + 0.002 * rng.standard_normal(T.size)) * M_PER_PX
    d = T - T.mean()
    r = x - np.polyval(np.polyfit(d, x, 2), d)
    rms = float(np.sqrt(np.mean(r**2)))
    old = math.sqrt(2.0) * rms / (T[-1] - T[0])
    assert 0.75 * rms < _smooth_rms(d, x, 2) <= rms            # measured 0.83
    assert 0.75 * old < _pixel_locking_u(x, M_PER_PX, T) <= old


def test_smooth_rms_of_white_noise_is_near_zero_on_average():
    rng = np.random.default_rng(5)
    d = T - T.mean()
    s2 = [_smooth_rms(d, rng.standard_normal(T.size), 2) ** 2 for _ in range(400)]
    assert np.mean(s2) < 0.08              # the noise's own variance is 1


def test_lines_share_one_autocorrelation(monkeypatch):
    # 4 % noise, 8-bit: every line's u is redone with the ρ of all three lines' residuals
    import bondlab.vision.track as track_mod
    from bondlab.steady import fit_residuals, pooled_autocorrelation

    calls = []
    real = track_mod.fit_steady_velocity

    def spy(t, x, *args, **kwargs):
        fit = real(t, x, *args, **kwargs)
        calls.append((kwargs.get("rho"), fit_residuals(t, x, fit), fit))
        return fit

    monkeypatch.setattr(track_mod, "fit_steady_velocity", spy)
    spec = WaveSpec(shape=(80, 256), n_frames=24, fps=12.0, px_mm_x=10.0, supersample=1,
                    noise_rel=0.04, bit_depth=8, velocity_m_s=0.009, x0_m=3e-3, seed=8)
    res = front_velocity(track_fronts(render_frames(spec)[0]))
    assert res.status == "steady" and len(calls) == 6
    first, second = calls[:3], calls[3:]
    rho = pooled_autocorrelation([part for _, part, _ in first])
    assert all(given is None for given, _, _ in first)
    assert all(given == rho for given, _, _ in second)
    for (_, _, a), (_, _, b), ln in zip(first, second, res.lines, strict=True):
        # same window and velocity; u from the shared ρ
        assert (a.t_start_s, a.t_end_s, a.velocity_m_s) == (b.t_start_s, b.t_end_s,
                                                             b.velocity_m_s)
        assert b.autocorrelation == rho
        assert ln.velocity_m_s == b.velocity_m_s
