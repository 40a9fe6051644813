"""A fast front, crossing the field in a few dozen frames (a high-speed IR camera at
1700 frames/s, issue 17): the tracker follows it on every frame and recovers the
rendered velocity."""

import pytest

from bondlab.synth import WaveSpec, render_frames
from bondlab.vision import front_velocity, track_fronts


@pytest.mark.parametrize(("shape", "px_mm", "crossing_frames", "seed"), [
    ((128, 640), 20.0, 30, 1),   # 21 px per frame
    ((96, 256), 10.0, 12, 2),    # 21 px per frame on a narrow field
])
def test_front_crossing_in_a_few_dozen_frames(shape, px_mm, crossing_frames, seed):
    field_m = shape[1] / px_mm * 1e-3
    fps = 1700.0
    v = field_m / crossing_frames * fps
    spec = WaveSpec(shape=shape, px_per_mm_x=px_mm, n_frames=crossing_frames, fps=fps,
                    velocity_m_s=v, x0_m=0.1 * field_m, supersample=1, noise_rel=0.02,
                    seed=seed)
    tracked = track_fronts(render_frames(spec)[0])
    res = front_velocity(tracked)
    assert res.status == "steady"
    for ln in res.lines:
        # seen on every frame until it leaves the field (0.9 of it to cross)
        assert ln.frames_seen >= int(0.85 * crossing_frames)
        # observed <= 0.02 % over seeds 1-3 (2 % noise): 0.1 % is a 5x margin
        assert abs(ln.velocity_m_s / v - 1.0) < 1e-3
    assert abs(res.velocity_m_s / v - 1.0) < 1e-3
    assert res.velocity_u_m_s < 2e-3 * v
