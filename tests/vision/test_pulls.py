"""Calibration of the tracker's velocity uncertainty on rendered recordings (a small
version of bench/pulls.py), the drift test and the statuses of short recordings."""

import math

import numpy as np
import pytest

from bondlab.synth import MemorySequence, WaveSpec, front_positions_m, render_frames
from bondlab.vision import front_velocity, track_fronts

SMALL = {"shape": (80, 256), "n_frames": 24, "fps": 12.0, "px_per_mm_x": 10.0,
         "supersample": 1, "noise_rel": 0.01}

#: 8 recordings in each of 5 conditions the tracker claims
CONDITIONS = [
    {},
    {"noise_rel": 0.04, "bit_depth": 8},
    {"drop_fraction": 0.15},
    {"jitter_s": 3e-3},
    {"n_particles": 8, "tilt_rad": math.radians(2.0)},
]


def _window_truth(spec, line):
    t = np.array([(f - 1) / spec.fps for f in line.frames_fitted])
    x = np.array([front_positions_m(spec, tt, [line.y_m * spec.px_per_m_y])[0] for tt in t])
    return float(np.polyfit(t, x, 1)[0])


def test_velocity_pulls_are_calibrated_on_40_recordings():
    pulls = []
    for c, over in enumerate(CONDITIONS):
        for seed in range(8):
            rng = np.random.default_rng([c, seed])
            spec = WaveSpec(**{**SMALL, **over, "velocity_m_s": rng.uniform(0.006, 0.012),
                               "x0_m": rng.uniform(2e-3, 4e-3), "seed": 100 * c + seed})
            res = front_velocity(track_fronts(render_frames(spec)[0]))
            assert res.status == "steady"
            fitted = [ln for ln in res.lines if ln.velocity_m_s is not None]
            truth = float(np.mean([_window_truth(spec, ln) for ln in fitted]))
            assert truth == pytest.approx(spec.velocity_m_s, rel=1e-12)  # steady fronts
            pulls.append((res.velocity_m_s - truth) / res.velocity_u_m_s)
    pulls = np.array(pulls)
    assert pulls.size == 40
    # measured: mean −0.11, std 0.91, none beyond 2; the bounds are ~1.5–3 standard errors
    # of 40 pulls (std ± 0.11, mean ± 0.16) around calibrated values
    assert 0.75 <= pulls.std(ddof=1) <= 1.3
    assert abs(pulls.mean()) < 0.45
    assert np.mean(np.abs(pulls) > 2.0) <= 0.125


def test_front_whose_speed_falls_2_percent_is_drifting():
    # local speed v (1 + 0.086 e^{−t/1 s}): falls 1.9 % over the last second of the 2 s
    # record, the shortest window the tracker may keep
    spec = WaveSpec(**{**SMALL, "velocity_m_s": 0.01, "x0_m": 2e-3, "relax_rel": 0.086,
                       "relax_tau_s": 1.0, "seed": 4})
    res = front_velocity(track_fronts(render_frames(spec)[0]))
    assert res.status == "drifting"
    for ln in res.lines:
        assert ln.status == "drifting"
        assert 0.005 < ln.drift_rel < 0.015            # halves differ by ~half the fall
        assert ln.t_start_s >= 0.9                     # trimmed to the last half
        v_win = _window_truth(spec, ln)
        assert abs(ln.velocity_m_s - v_win) < 3.0 * ln.velocity_u_m_s
    assert res.velocity_m_s / spec.velocity_m_s - 1 > 0.01   # not the steady speed
    steady = WaveSpec(**{**SMALL, "velocity_m_s": 0.01, "x0_m": 2e-3, "seed": 4})
    assert front_velocity(track_fronts(render_frames(steady)[0])).status == "steady"


def _subsequence(seq, keep):
    return MemorySequence([seq.frames[k] for k in keep], seq.frame_numbers[keep],
                          seq.times_s[keep], [], seq.px_per_mm_x, seq.px_per_mm_y)


def test_a_single_frame_is_too_few_frames_not_too_fast():
    seq, _ = render_frames(WaveSpec(**{**SMALL, "n_frames": 6, "seed": 2}))
    for keep in ([0], [0, 1]):
        res = front_velocity(track_fronts(_subsequence(seq, keep)))
        assert res.status == "too_few_frames"
        assert res.velocity_m_s is None and res.velocity_u_m_s is None
        assert res.velocity_lower_bound_m_s is None
        assert all(ln.status == "too_few_frames" and ln.frames_seen == len(keep)
                   for ln in res.lines)
