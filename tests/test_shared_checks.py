"""The scattered validators of synth, energy and io go through bondlab._validate.

Same messages as before (the error line names the source, the field, what was expected and
the value as given); ``expose`` now refuses a bad blur or noise itself, before any pixel.
"""

import math

import numpy as np
import pytest

from bondlab._validate import finite_number
from bondlab.energy._checks import checked
from bondlab.energy.materials import Material
from bondlab.errors import InputError
from bondlab.io.calibration import manual_calibration
from bondlab.synth.blade import render_stopped_front
from bondlab.synth.disk import render_disk
from bondlab.synth.render import expose


def test_coerce_reads_what_float_reads_and_reports_the_value_as_given():
    assert finite_number("0.25", "s", "x", positive=True, coerce=True) == 0.25
    assert finite_number(True, "s", "x", coerce=True) == 1.0
    with pytest.raises(InputError, match=r"^s: x: expected a finite number > 0, got 'abc'$"):
        finite_number("abc", "s", "x", positive=True, coerce=True)
    with pytest.raises(InputError, match=r"got '-1'$"):
        finite_number("-1", "s", "x", non_negative=True, coerce=True)
    with pytest.raises(InputError):                       # without coerce a string is refused
        finite_number("0.25", "s", "x")


@pytest.mark.parametrize(("value", "zero", "message"), [
    ("nan", False, "adhesion_energy: L: expected a positive number in m, got 'nan'"),
    (0.0, False, "adhesion_energy: L: expected a positive number in m, got 0.0"),
    (-1e-3, True, "adhesion_energy: L: expected a non-negative number in m, got -0.001"),
    (None, False, "adhesion_energy: L: expected a positive number in m"),
])
def test_dcb_check_messages(value, zero, message):
    with pytest.raises(InputError) as err:
        checked(value, "adhesion_energy", "L", zero=zero)
    assert str(err.value) == message
    assert checked("3e-4", "adhesion_energy", "L") == pytest.approx(3e-4, rel=0, abs=0)


def test_material_and_renderers_keep_their_messages():
    with pytest.raises(InputError) as err:
        Material("m", E=-1.0, nu=0.2)
    assert str(err.value) == "material 'm': E: expected a positive modulus in Pa, got -1.0"
    with pytest.raises(InputError) as err:
        render_stopped_front(0.04, tb_m=math.inf)
    assert str(err.value) == "render_stopped_front: tb_m: expected a positive number, got inf"
    with pytest.raises(InputError) as err:
        render_stopped_front(0.04, b_m=-1e-3)
    assert str(err.value) == ("render_stopped_front: b_m: expected a non-negative number, "
                              "got -0.001")
    with pytest.raises(InputError) as err:
        render_disk((32, 32), 0.0, 10.0)
    assert str(err.value) == "render_disk: diameter_mm: expected a positive number, got 0.0"


def test_calibration_scale_messages():
    with pytest.raises(InputError, match=r"px_per_mm_x: expected a number, got 'x'"):
        manual_calibration("x")
    with pytest.raises(InputError, match=r"px_per_mm_x: expected a positive finite number, got 0"):
        manual_calibration(0)
    with pytest.raises(InputError, match=r"u_x: expected a finite number >= 0, got -0.1"):
        manual_calibration(5.0, u_x=-0.1)
    assert manual_calibration("5").px_per_mm_x == 5.0


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"blur_px": -1.0}, "expose: blur_px: expected a finite number >= 0, got -1.0"),
    ({"blur_px": math.nan}, "expose: blur_px: expected a finite number >= 0, got nan"),
    ({"noise_rel": -0.1}, "expose: noise_rel: expected a finite number >= 0, got -0.1"),
    ({"bit_depth": 10}, "render: bit_depth: expected 8, 12 or 16, got 10"),
])
def test_expose_refuses_a_bad_camera(kwargs, message):
    with pytest.raises(InputError) as err:
        expose(np.ones((2, 2)), **kwargs)
    assert str(err.value) == message
