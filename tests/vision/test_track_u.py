"""The tracker's velocity uncertainty (bondlab.vision.track): the lines share one ρ,
measured on all their residuals."""

from bondlab.synth import WaveSpec, render_frames
from bondlab.vision import front_velocity, track_fronts


def test_lines_share_one_autocorrelation(monkeypatch):
    # 4 % noise, 8-bit: every line's u is redone with the ρ of all three lines' residuals
    import bondlab.vision.velocity as velocity_mod
    from bondlab.steady import fit_residuals, pooled_autocorrelation

    calls = []
    real = velocity_mod.fit_steady_velocity

    def spy(t, x, *args, **kwargs):
        fit = real(t, x, *args, **kwargs)
        calls.append((kwargs.get("rho"), fit_residuals(t, x, fit), fit))
        return fit

    monkeypatch.setattr(velocity_mod, "fit_steady_velocity", spy)
    spec = WaveSpec(shape=(80, 256), n_frames=24, fps=12.0, px_per_mm_x=10.0, supersample=1,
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
