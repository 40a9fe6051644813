"""The frame locator (bondlab.vision.locate) and its settings record: the batched path
gives exactly what the one-profile path gives, and the old names and keywords still work."""

import numpy as np
import pytest
from scipy.ndimage import gaussian_filter1d

from bondlab.errors import InputError
from bondlab.synth import WaveSpec, front_positions_m, render_frames, render_wave_frame
from bondlab.vision import (
    LineSet,
    LocatorSettings,
    front_position,
    line_profile,
    locate,
    measuring_lines,
    track_fronts,
)
from bondlab.vision.front import _filter_profiles, _kernels, _row_median


def test_cached_weights_are_gaussian_filter1d_bit_for_bit():
    p = np.random.default_rng(1).normal(500.0, 40.0, (3, 333))
    for sigma in (0.7, 2.0, 3.3):
        f = _filter_profiles(p, LocatorSettings(sigma_px=sigma))
        assert np.array_equal(f.deriv, gaussian_filter1d(p, sigma, order=1, mode="nearest"))
        assert np.array_equal(f.smooth, gaussian_filter1d(p, sigma, mode="nearest"))
        assert _kernels(sigma)[0].flags.writeable is False


def test_row_median_is_numpy_median():
    rng = np.random.default_rng(2)
    for m in (1, 2, 5, 638, 639):
        a = np.round(rng.normal(0.0, 3.0, (3, m)), 1)
        assert np.array_equal(_row_median(a), np.median(a, axis=1))
    a = rng.normal(size=(2, 9))
    a[1, 3] = np.nan
    assert np.array_equal(_row_median(a), np.median(a, axis=1), equal_nan=True)


def test_settings_record_and_old_keywords_give_the_same_point():
    x = np.arange(300.0)
    p = 1000.0 - 550.0 / (1.0 + np.exp(-(x - 140.3) / 1.2))
    p += np.random.default_rng(3).normal(0.0, 4.0, x.size)
    s = LocatorSettings(sigma_px=1.5, method="erf", min_snr=5.0, rel_strength=0.5)
    a = front_position(p, s, search_px=(100, 200))
    b = front_position(p, search_px=(100, 200), sigma_px=1.5, method="erf", min_snr=5.0,
                       rel_strength=0.5)
    c = front_position(p, {"sigma_px": 1.5, "method": "erf", "min_snr": 5.0,
                           "rel_strength": 0.5}, search_px=(100, 200))
    assert a == b == c and abs(a.x_px - 140.3) < 0.1
    assert LocatorSettings.coerce(s) is s
    assert LocatorSettings.coerce(s, min_snr=7.0).min_snr == 7.0
    with pytest.raises(TypeError, match="sigma"):
        front_position(p, sigmapx=2.0)
    with pytest.raises(InputError, match="method"):
        LocatorSettings(method="canny")
    with pytest.raises(InputError, match="sigma_px"):
        LocatorSettings(sigma_px=-1.0)
    with pytest.raises(AttributeError):
        s.sigma_px = 3.0  # frozen


@pytest.mark.parametrize("dtype", [np.uint16, np.uint8, np.float32])
def test_lineset_profiles_are_line_profile_exactly(dtype):
    rng = np.random.default_rng(4)
    img = (rng.random((40, 120)) * (200 if dtype == np.uint8 else 60000)).astype(dtype)
    same = measuring_lines([(0, 40)], 3)          # equal widths: one gathered call
    mixed = measuring_lines([(0, 12), (14, 40)])  # two strips, unequal widths
    edge = same.assign(row=[0, 20, 39])           # bands clipped at the frame's edges
    for geom in (same, mixed, edge):
        got = LineSet(geom, img.shape).profiles(img)
        want = np.stack([line_profile(img, r, w) for r, w in zip(geom["row"],
                                                                geom["width_px"],
                                                                strict=True)])
        assert np.array_equal(got, want)


def test_locate_one_frame_against_truth_and_front_position():
    spec = WaveSpec(shape=(96, 256), px_per_mm_x=10.0, x0_m=9e-3, supersample=2,
                    noise_rel=0.01, seed=5)
    img = render_wave_frame(spec, 0.0, rng=np.random.default_rng(5))
    table = locate(img)
    assert list(table.columns) == ["line", "row", "x_px", "quality", "snr", "step"]
    truth = front_positions_m(spec, 0.0, table["row"].tolist()) * spec.px_per_m_x
    # the intensity edge lies a constant ~1-3 px ahead of the contact line
    assert np.all(np.abs(table["x_px"] - truth - 2.0) < 2.0)
    for line in table.itertuples():
        width = int(measuring_lines([(int(spec.beam_edges[0]), int(spec.beam_edges[1]))],
                                    3)["width_px"][0])
        assert line.x_px == front_position(line_profile(img, line.row, width)).x_px
    with pytest.raises(InputError, match="frame"):
        locate(np.zeros((3, 4, 5)))


def test_track_fronts_takes_the_settings_record():
    seq, _ = render_frames(WaveSpec(shape=(64, 200), n_frames=10, supersample=1, seed=6))
    a = track_fronts(seq, sigma_px=2.5, min_snr=5.0)
    b = track_fronts(seq, locator=LocatorSettings(sigma_px=2.5, min_snr=5.0))
    assert a.fronts.equals(b.fronts) and a.metadata == b.metadata


def test_old_homes_still_export_their_names():
    import importlib

    import bondlab.vision.velocity as vel
    from bondlab.vision import track

    # bondlab.vision.locate is the function (as trackpy.locate); the module by its path
    loc = importlib.import_module("bondlab.vision.locate")
    assert locate is loc.locate
    from bondlab.vision.front import front_contour

    assert front_contour is loc.front_contour
    for name in track.__all__:
        assert hasattr(track, name)
    assert track.front_velocity is vel.front_velocity and track.STATUSES is vel.STATUSES
    assert track._LineFollower is loc._LineFollower and callable(track._consensus_fix)
    assert callable(track._scale)
