"""The steady-window fit (bondlab.steady): drift test, autocorrelated residuals."""

import numpy as np
import pytest

from bondlab.steady import (
    correlated_slope_u,
    fit_residuals,
    fit_steady_velocity,
    heavy_tailed,
    heteroscedastic_slope_u,
    pooled_autocorrelation,
    residual_autocorrelation,
    student_factor,
)

V0 = 0.01           # m/s
NOISE_M = 2e-6      # 0.02 px at 10 px/mm: what the tracker achieves on clean frames


def relaxing_front(t, delta, tau):
    """x(t) of a front whose speed v0 (1 + δ e^{−t/τ}) relaxes to v0."""
    return 3e-3 + V0 * t + V0 * delta * tau * -np.expm1(-t / tau)


def window_mean_speed(t, delta, tau):
    """Least-squares slope of the noiseless trajectory over t: what the fit estimates."""
    return float(np.polyfit(t, relaxing_front(t, delta, tau), 1)[0])


def test_window_whose_speed_falls_2_percent_is_drifting():
    # 2 s at 12 fps; τ = 1 s, δ = 0.086: the local speed falls by 2.0 % over the last
    # second, the shortest window the test may keep (the record's last half)
    t = np.arange(24) / 12.0
    delta, tau = 0.086, 1.0
    fall = delta * (np.exp(-t[12] / tau) - np.exp(-t[-1] / tau))
    assert fall == pytest.approx(0.019, abs=0.001)
    rng = np.random.default_rng(3)
    x = relaxing_front(t, delta, tau) + NOISE_M * rng.standard_normal(t.size)
    plain = fit_steady_velocity(t, x)              # no drift test: the old behaviour
    assert not plain.drifting
    assert plain.velocity_u_m_s / plain.velocity_m_s < 1.5e-3  # u ≈ 0.1 %, "steady" ...
    assert plain.drift_rel > 10 * plain.velocity_u_m_s / plain.velocity_m_s  # ... drift 1 %
    fit = fit_steady_velocity(t, x, correlated=True, drift_z=3.0)
    assert fit.drifting and fit.drift_z > 10.0
    assert fit.t_start_s == pytest.approx(t[12])               # trimmed to the last half
    # the halves' slopes differ by about half the fall over the window
    assert 0.006 < fit.drift_rel < 0.014
    # the velocity is the window's mean speed, within its uncertainty
    sel = t >= fit.t_start_s
    v_win = window_mean_speed(t[sel], delta, tau)
    assert abs(fit.velocity_m_s - v_win) < 3.0 * fit.velocity_u_m_s
    assert fit.velocity_m_s / V0 - 1 > 0.01                    # above the steady speed


def test_initiation_transient_is_trimmed_and_the_rest_is_steady():
    t = np.arange(48) / 12.0
    rng = np.random.default_rng(5)
    delta, tau = 0.3, 0.15       # 30 % faster at t = 0, < 1e-5 after 2 s
    x = relaxing_front(t, delta, tau) + NOISE_M * rng.standard_normal(t.size)
    fit = fit_steady_velocity(t, x, correlated=True, drift_z=3.0)
    assert not fit.drifting
    assert abs(fit.velocity_m_s / V0 - 1) < 3.0 * fit.velocity_u_m_s / V0
    assert fit.velocity_u_m_s / V0 < 2e-4


def test_steady_fronts_are_rarely_flagged():
    t = np.arange(24) / 12.0
    rng = np.random.default_rng(11)
    flagged = sum(
        fit_steady_velocity(t, 3e-3 + V0 * t + NOISE_M * rng.standard_normal(t.size),
                            correlated=True, drift_z=3.0).drifting
        for _ in range(200))
    assert flagged <= 6          # z > 3 with 20 degrees of freedom: ~0.7 % expected


def test_residual_autocorrelation_of_white_noise_is_unbiased():
    t = np.arange(30) / 12.0
    rng = np.random.default_rng(2)
    rhos = []
    for _ in range(400):
        x = V0 * t + NOISE_M * rng.standard_normal(t.size)
        r = x - np.polyval(np.polyfit(t, x, 1), t)
        rhos.append(residual_autocorrelation(t, r))
    # clipped at 0: half of them are 0, the rest small
    assert np.median(rhos) < 0.02 and np.mean(rhos) < 0.08


def test_slope_uncertainty_with_ar1_errors_is_calibrated():
    # AR(1) position errors, ρ = 0.6: the white-noise standard error is too small by
    # sqrt((1 + ρ)/(1 − ρ)) = 2; the corrected one gives pulls of standard deviation ≈ 1
    t = np.arange(40) / 12.0
    rho, n_runs = 0.6, 400
    rng = np.random.default_rng(7)
    white, corrected = [], []
    for _ in range(n_runs):
        e = np.empty(t.size)
        e[0] = rng.standard_normal() / np.sqrt(1 - rho**2)
        for i in range(1, t.size):
            e[i] = rho * e[i - 1] + rng.standard_normal()
        x = V0 * t + NOISE_M * e
        v, u_c, _, _ = correlated_slope_u(t, x)
        u_w = fit_steady_velocity(t, x, (t[0], t[-1])).velocity_u_m_s
        white.append((v - V0) / u_w)
        corrected.append((v - V0) / u_c)
    assert np.std(white) > 1.5
    assert 0.8 < np.std(corrected) < 1.25


def test_student_factor_is_the_t_standard_deviation():
    assert student_factor(4) == pytest.approx(np.sqrt(2.0), rel=1e-12)
    assert student_factor(10) == pytest.approx(np.sqrt(10 / 8), rel=1e-12)
    assert student_factor(2) == 1.0                     # no finite variance: not scaled
    rng = np.random.default_rng(0)
    t4 = rng.standard_t(4, 200_000)
    assert np.std(t4) == pytest.approx(student_factor(4), rel=0.03)


def test_short_drifting_window_is_calibrated():
    # a front relaxing fast (τ 0.6 s, +8 %) seen on 10 frames at 12 fps: drifting. Its
    # noise comes from the residuals about a cubic (a parabola's hold the cubic term of
    # the relaxation: u twice too large), with ν = 6 degrees of freedom scaled by the t
    # factor; pulls against the window's mean speed have standard deviation 1
    t = 0.4 + np.arange(10) / 12.0
    delta, tau = 0.08, 0.6
    rng = np.random.default_rng(21)
    v_win = window_mean_speed(t, delta, tau)
    pulls, drifting = [], 0
    for _ in range(400):
        x = relaxing_front(t, delta, tau) + NOISE_M * rng.standard_normal(t.size)
        fit = fit_steady_velocity(t, x, correlated=True, drift_z=3.0)
        drifting += fit.drifting
        if fit.drifting:
            pulls.append((fit.velocity_m_s - v_win) / fit.velocity_u_m_s)
    pulls = np.array(pulls)
    assert drifting > 300
    assert abs(pulls.mean()) < 0.15
    assert 0.85 < pulls.std(ddof=1) < 1.15
    assert np.mean(np.abs(pulls) > 2.0) < 0.08


def test_residual_autocorrelation_after_a_cubic():
    # AR(1), ρ = 0.5, 60 points: the estimate from a cubic's residuals, corrected for the
    # fit (ρ₀ and the attenuation 1 − 3p/n, p = 4), is unbiased within 0.06
    t = np.arange(60) / 12.0
    rng = np.random.default_rng(8)
    rhos = []
    for _ in range(300):
        e = np.empty(t.size)
        e[0] = rng.standard_normal() / np.sqrt(1 - 0.25)
        for i in range(1, t.size):
            e[i] = 0.5 * e[i - 1] + rng.standard_normal()
        r = e - np.polyval(np.polyfit(t, e, 3), t)
        rhos.append(residual_autocorrelation(t, r, degree=3))
    assert np.mean(rhos) == pytest.approx(0.5, abs=0.06)
    # too few residuals to measure it from a cubic: 0
    assert residual_autocorrelation(t[:15], r[:15], degree=3) == 0.0


def _bubble_record(rng, t):
    """White noise plus one bubble event: the front displaced one way on a frame and the
    other way on the next (the bubble comes, then goes), 15–40 times the noise."""
    e = NOISE_M * rng.standard_normal(t.size)
    k = int(rng.integers(0, t.size - 1))
    a = NOISE_M * rng.uniform(15, 40) * rng.choice([-1.0, 1.0])
    e[k] += a
    e[k + 1] -= a * rng.uniform(0.6, 1.0)
    return 3e-3 + V0 * t + e


def test_bubble_events_use_the_cluster_robust_slope_u():
    # the white formula spreads the event's variance over every frame (pulls std ≈ 0.5);
    # the cluster-robust sandwich weights the event by its lever arm: std ≈ 1
    t = np.arange(24) / 12.0
    rng = np.random.default_rng(4)
    white, robust, heavy = [], [], 0
    for _ in range(400):
        x = _bubble_record(rng, t)
        r = x - np.polyval(np.polyfit(t, x, 1), t)
        v, u, _, rho = correlated_slope_u(t, x)
        if heavy_tailed(r):
            heavy += 1
            assert rho == 0.0
            assert u == pytest.approx(heteroscedastic_slope_u(t, r), rel=1e-12)
        u_w = fit_steady_velocity(t, x, (t[0], t[-1])).velocity_u_m_s
        white.append((v - V0) / u_w)
        robust.append((v - V0) / u)
    assert heavy > 380
    assert np.std(white) < 0.7
    assert 0.8 < np.std(robust) < 1.25
    # Gaussian residuals are rarely taken as heavy-tailed (0.3 % at 24 points)
    flagged = sum(heavy_tailed(rng.standard_normal(24)) for _ in range(2000))
    assert flagged < 30


def _three_lines(rng, t, rho):
    """Three lines' AR(1) position errors (unit variance), lag-1 correlation ρ."""
    w = rng.standard_normal((3, t.size))
    e = np.empty_like(w)
    e[:, 0] = w[:, 0]
    for i in range(1, t.size):
        e[:, i] = rho * e[:, i - 1] + np.sqrt(1.0 - rho**2) * w[:, i]
    return V0 * t + NOISE_M * e


def _mean_pulls(rng, t, rho, runs):
    """Pulls of the mean of three lines: with each line's own ρ̂, and with ρ pooled."""
    own, pooled = [], []
    for _ in range(runs):
        x = _three_lines(rng, t, rho)
        parts = [(t, xi - np.polyval(np.polyfit(t, xi, 1), t), 1) for xi in x]
        rho_p = pooled_autocorrelation(parts)
        for out, given in ((own, None), (pooled, rho_p)):
            fits = [correlated_slope_u(t, xi, given) for xi in x]
            err = np.mean([f[0] for f in fits]) - V0
            out.append(err / (np.sqrt(sum(f[1] ** 2 for f in fits)) / 3.0))
    return np.std(own), np.std(pooled)


def test_pooled_autocorrelation_calibrates_the_mean_of_three_lines():
    # 24 frames, three lines with one error process. With each line's own clipped ρ̂, the
    # mean's u² = Σ u_i²/9 is dominated by the line whose ρ̂ came out large, and the
    # mean's pulls are too narrow (white: std 0.91 over 3000 simulated recordings); with
    # ρ pooled over the lines they are calibrated (0.97; AR(1) ρ = 0.4: 1.02).
    # The two are compared on the same recordings (paired), so the gap is measured far
    # better than either std (±0.03 at 600 recordings; 900 recordings take ~4 s).
    t = np.arange(24) / 12.0
    own, pooled = _mean_pulls(np.random.default_rng(11), t, 0.0, 600)
    assert pooled - own > 0.03
    assert 0.88 < pooled < 1.08                   # this seed: 0.85 → 0.92
    own, pooled = _mean_pulls(np.random.default_rng(12), t, 0.4, 300)
    assert 0.9 < pooled < 1.12                    # this seed: 0.92 → 1.00


def test_pooled_autocorrelation_of_one_series_is_the_series_own():
    t = np.arange(30) / 12.0
    rng = np.random.default_rng(5)
    for _ in range(20):
        x = _three_lines(rng, t, 0.5)[0]
        r = x - np.polyval(np.polyfit(t, x, 1), t)
        assert pooled_autocorrelation([(t, r, 1)]) == pytest.approx(
            residual_autocorrelation(t, r), abs=1e-12)
    # too short to measure ρ: nothing to pool
    assert pooled_autocorrelation([(t[:6], r[:6], 1)]) is None
    # AR(1) ρ = 0.5 on 3 × 30 points: the pooled estimate is unbiased within its error
    est = [pooled_autocorrelation([(t, xi - np.polyval(np.polyfit(t, xi, 1), t), 1)
                                   for xi in _three_lines(rng, t, 0.5)]) for _ in range(300)]
    assert np.mean(est) == pytest.approx(0.5, abs=0.04)


def test_fit_with_a_given_rho_keeps_window_and_velocity():
    t = np.arange(36) / 12.0
    x = relaxing_front(t, 0.2, 0.3) + NOISE_M * np.random.default_rng(3).standard_normal(36)
    own = fit_steady_velocity(t, x, correlated=True, drift_z=3.0)
    given = fit_steady_velocity(t, x, correlated=True, drift_z=3.0, rho=0.5)
    assert (given.t_start_s, given.t_end_s, given.velocity_m_s, given.drifting) == (
        own.t_start_s, own.t_end_s, own.velocity_m_s, own.drifting)
    assert given.autocorrelation == 0.5
    part = fit_residuals(t, x, own)
    assert part is not None and part[0].size == own.n_points
    assert residual_autocorrelation(*part) == pytest.approx(own.autocorrelation, abs=1e-12)
