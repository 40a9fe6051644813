"""bondlab._validate: the shared input checks and the declarative table schema."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bondlab._validate import (
    ARGUMENT,
    Key,
    finite_number,
    flag_error,
    in_range,
    one_of,
    positive_int,
    read_keys,
)
from bondlab.batch import run_batch
from bondlab.errors import InputError


@pytest.mark.parametrize("value", [True, "1", None, math.nan, math.inf, -math.inf, [1.0]])
def test_finite_number_refuses(value):
    with pytest.raises(InputError, match=r"^f\.toml: a\.b: expected a finite number"):
        finite_number(value, "f.toml", "a.b")


@pytest.mark.parametrize(("value", "kw", "ok"), [
    (0.0, {"positive": True}, False), (-1e-300, {"non_negative": True}, False),
    (0.0, {"non_negative": True}, True), (1e-300, {"positive": True}, True),
    (np.float32(2.5), {"positive": True}, True), (np.int64(3), {}, True), (7, {}, True),
])
def test_finite_number_sign(value, kw, ok):
    if ok:
        got = finite_number(value, "s", "x", **kw)
        assert type(got) is float and got == float(value)
    else:
        with pytest.raises(InputError, match="expected a finite number >"):
            finite_number(value, "s", "x", **kw)


def test_expected_text_overrides():
    with pytest.raises(InputError) as exc:
        finite_number(0, "--px-mm", "px_mm", positive=True, expected="a positive pixel size")
    assert str(exc.value) == "--px-mm: px_mm: expected a positive pixel size, got 0"


def test_in_range_one_of_positive_int():
    assert in_range(0.5, "s", "nu", -1.0, 0.5) == 0.5
    with pytest.raises(InputError, match=r"expected a number in \(-1, 0.5\), got 0.5"):
        in_range(0.5, "s", "nu", -1.0, 0.5, closed=False)
    assert one_of("+y", "s", "direction", ("+x", "+y")) == "+y"
    with pytest.raises(InputError, match="expected one of a, b, got 'c'"):
        one_of("c", "s", "k", ("a", "b"))
    assert positive_int(3, "s", "lines") == 3
    for bad in (0, 2.0, True):
        with pytest.raises(InputError, match="expected an integer >= 1"):
            positive_int(bad, "s", "lines")


SCHEMA = (
    Key("sample", "str", required=True, expected="a sample id string"),
    Key("lines", "int", 3, minimum=1),
    Key("width_m", "positive"),
    Key("kind", "choice", "wave", choices=("wave", "blade")),
    Key("set", "str_list", []),
    Key("wafers", "table", {}),
)


def test_read_keys_defaults_and_conversion():
    got = read_keys({"sample": "B1", "width_m": 2}, SCHEMA, "e.toml")
    assert got == {"sample": "B1", "lines": 3, "width_m": 2.0, "kind": "wave", "set": [],
                   "wafers": {}}
    assert type(got["width_m"]) is float


@pytest.mark.parametrize(("table", "message"), [
    ({}, "e.toml: sample: expected a sample id string"),
    ({"sample": ""}, "e.toml: sample: expected a sample id string, got ''"),
    ({"sample": "a", "colour": 1}, "e.toml: colour: expected one of kind, lines, sample, set, "
                                   "wafers, width_m (unknown key)"),
    ({"sample": "a", "lines": 0}, "e.toml: lines: expected an integer >= 1, got 0"),
    ({"sample": "a", "width_m": "2 cm"}, "e.toml: width_m: expected a finite number > 0, "
                                         "got '2 cm'"),
    ({"sample": "a", "kind": "x"}, "e.toml: kind: expected one of wave, blade, got 'x'"),
    ({"sample": "a", "set": ["a", 1]}, "e.toml: set: expected a list of strings, got ['a', 1]"),
    ({"sample": "a", "wafers": 3}, "e.toml: wafers: expected a table [wafers], got 3"),
])
def test_read_keys_refusals(table, message):
    with pytest.raises(InputError) as exc:
        read_keys(table, SCHEMA, "e.toml")
    assert str(exc.value) == message


def test_read_keys_prefix_and_lenient_tables():
    keys = (Key("px_mm", "positive"),)
    assert read_keys({"other": 1}, keys, "e.toml", "calibration.", strict=False) == {
        "px_mm": None}
    with pytest.raises(InputError, match=r"^e\.toml: calibration\.px_mm: expected"):
        read_keys({"px_mm": -1}, keys, "e.toml", "calibration.")


def test_flag_error_maps_only_library_arguments():
    arg = InputError(ARGUMENT, "workers", "an integer >= 1", 0)
    assert str(flag_error(arg, {"workers": "--workers"})).startswith("--workers: workers:")
    assert flag_error(arg, {}) is arg  # no flag known: unchanged
    other = InputError("e.toml", "workers", "an integer >= 1", 0)
    assert flag_error(other, {"workers": "--workers"}) is other


def test_library_error_names_the_argument(tmp_path):
    with pytest.raises(InputError) as exc:
        run_batch(tmp_path, tmp_path / "out", workers=0)
    assert (exc.value.source, exc.value.field) == (ARGUMENT, "workers")
