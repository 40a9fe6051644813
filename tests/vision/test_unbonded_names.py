"""measure_unbonded's SI keywords (issue 16 §2) and the stopped-front picture's colour policy
(§4): mm_per_px=, b= and b_u= (m) with px_mm=, b_mm=, b_u_mm= kept as deprecated aliases;
UnbondedLength.m_per_px with px_m deprecated; read_image through bondlab.io's."""

import warnings

import cv2
import numpy as np
import pandas as pd
import pytest
import tifffile

from bondlab.errors import InputError
from bondlab.io import read_image as io_read_image
from bondlab.synth.blade import render_stopped_front
from bondlab.vision.unbonded import measure_unbonded, read_image

TB = 310e-6


@pytest.fixture(scope="module")
def front():
    return render_stopped_front(0.035, rows=40, noise_rel=0.02, rng=8)


def _same(r1, r2):
    assert r1.as_dict() == r2.as_dict()  # bit for bit, every line's record included
    pd.testing.assert_frame_equal(r1.lines, r2.lines, check_exact=True)
    assert r1.extrema.keys() == r2.extrema.keys()
    for k in r1.extrema:
        np.testing.assert_array_equal(r1.extrema[k], r2.extrema[k])
    assert r1.m_per_px == r2.m_per_px


def test_old_keywords_warn_and_give_the_same_result(front):
    new = measure_unbonded(front.image, mm_per_px=0.05, tb=TB, b=0.7e-3, b_u=0.1e-3)
    with pytest.warns(DeprecationWarning) as record:
        old = measure_unbonded(front.image, px_mm=0.05, tb=TB, b_mm=0.7, b_u_mm=0.1)
    messages = [str(w.message) for w in record]
    assert len(messages) == 3
    for old_name, new_name in (("px_mm", "mm_per_px"), ("b_mm", "b"), ("b_u_mm", "b_u")):
        assert any(m.startswith(f"{old_name}= is deprecated") and f"pass {new_name}=" in m
                   for m in messages), (old_name, messages)
    assert all(w.filename == __file__ for w in record)  # the caller's line, not the library's
    _same(old, new)
    assert new.b == pytest.approx(0.7e-3, rel=1e-15) and new.b_u == pytest.approx(1e-4,
                                                                                  rel=1e-15)
    assert new.m_per_px == pytest.approx(5e-5, rel=1e-15)
    assert abs(new.L - (0.035 - 0.3e-3)) < 0.1e-3  # rendered with b = 1 mm: L is 0.3 mm short


def test_defaults_are_one_mm_of_bevel(front):
    default = measure_unbonded(front.image, mm_per_px=0.05, tb=TB)
    assert (default.b, default.b_u) == (1e-3, 5e-5)
    with pytest.warns(DeprecationWarning, match="pass b= \\(in metres\\)"):
        old = measure_unbonded(front.image, mm_per_px=0.05, tb=TB, b_mm=1.0, b_u=5e-5)
    _same(default, old)


@pytest.mark.parametrize(("kwargs", "field"), [
    ({"mm_per_px": 0.05, "px_mm": 0.05}, "mm_per_px"),
    ({"mm_per_px": 0.05, "b": 1e-3, "b_mm": 1.0}, "b"),
    ({"mm_per_px": 0.05, "b_u": 0.0, "b_u_mm": 0.0}, "b_u"),
])
def test_a_keyword_and_its_alias_together_are_an_input_error(front, kwargs, field):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # refused before any warning
        with pytest.raises(InputError) as info:
            measure_unbonded(front.image, tb=TB, **kwargs)
    assert info.value.field == field
    assert "not both" in str(info.value)


def test_errors_name_the_keyword_given(front):
    with pytest.raises(InputError) as info:
        measure_unbonded(front.image, mm_per_px=0.0, tb=TB)
    assert str(info.value) == "argument: mm_per_px: expected a positive number, got 0.0"
    with pytest.warns(DeprecationWarning), pytest.raises(InputError) as info:
        measure_unbonded(front.image, px_mm=-1.0, tb=TB)
    assert str(info.value) == "--px-mm: px_mm: expected a positive number, got -1.0"
    with pytest.raises(InputError) as info:
        measure_unbonded(front.image, mm_per_px=0.05, tb=TB, b=-1e-3)
    assert (info.value.source, info.value.field) == ("argument", "b")
    with pytest.raises(TypeError, match="mm_per_px"):
        measure_unbonded(front.image, tb=TB)


def test_px_m_is_a_deprecated_alias_of_m_per_px(front):
    r = measure_unbonded(front.image, mm_per_px=0.05, tb=TB)
    with pytest.warns(DeprecationWarning, match="m_per_px"):
        assert r.px_m == r.m_per_px == 0.05 * 1e-3


def test_colour_picture_is_the_mean_of_its_channels(front, tmp_path):
    gray = (front.image >> 8).astype(np.uint8)  # 8-bit: PNG and BMP in colour
    tifffile.imwrite(tmp_path / "gray.tif", gray)
    cv2.imwrite(str(tmp_path / "grey3.png"), np.dstack([gray] * 3))
    tint = np.dstack([gray, gray // 2, np.full_like(gray, 7), np.zeros_like(gray)])  # + alpha
    cv2.imwrite(str(tmp_path / "rgba.png"), tint)
    g = read_image(tmp_path / "gray.tif")
    assert g.dtype == np.uint8
    g3 = read_image(tmp_path / "grey3.png")
    assert g3.dtype == np.float64 and np.array_equal(g3, g)  # three equal channels: exact
    rgba = read_image(tmp_path / "rgba.png")
    np.testing.assert_allclose(rgba, (gray + (gray // 2).astype(float) + 7.0) / 3.0,
                               rtol=1e-15)
    _same(measure_unbonded(g3, mm_per_px=0.05, tb=TB), measure_unbonded(g, mm_per_px=0.05,
                                                                         tb=TB))
    for reader in (io_read_image, lambda p: read_image(p, colour="refuse")):
        with pytest.raises(InputError, match="grayscale"):
            reader(tmp_path / "grey3.png")
    with pytest.raises(InputError) as info:
        read_image(tmp_path / "gray.tif", colour="luma")
    assert info.value.field == "colour"


def test_the_one_reader_refuses_what_bondlab_io_refuses(tmp_path):
    tifffile.imwrite(tmp_path / "float.tif", np.ones((8, 40), np.float32))
    with pytest.raises(InputError, match="uint8 or uint16"):
        read_image(tmp_path / "float.tif")
    cv2.imwrite(str(tmp_path / "x.png"), np.zeros((8, 40, 3), np.uint8))
    assert read_image(tmp_path / "x.png").shape == (8, 40)
    (tmp_path / "x.gif").write_bytes(b"GIF89a")
    with pytest.raises(InputError, match="extension"):
        read_image(tmp_path / "x.gif")
