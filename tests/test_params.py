"""Scene schema: defaults, TOML round trip, overrides, and one-line validation errors."""

import math
import re

import numpy as np
import pytest

from bondlab.errors import InputError
from bondlab.masks import cavity_depth, list_masks, load_mask
from bondlab.params import Scene, load_scene, model_dir


def test_bundled_scenes_load():
    beam = load_scene("thesis_beam")
    assert beam.plate.width == 0.02 and beam.scenario == "wave"
    one_d = load_scene(model_dir() / "scenes" / "thesis_beam_1d.toml")
    assert math.isinf(one_d.plate.width) and one_d.plate.is_1d
    blade = load_scene("thesis_blade")
    assert blade.scenario == "blade" and blade.blade.thickness == 100e-6
    assert beam == Scene(name="thesis_beam")  # the file spells out the defaults


def test_toml_round_trip():
    s = Scene().with_overrides(["plate.width=inf", "adhesion.Ea=0.08", "initial.profile=cubic"])
    back = Scene.from_dict(__import__("tomllib").loads(s.to_toml()))
    assert back == s
    assert back.digest() == s.digest()
    assert Scene().digest() != s.digest()


@pytest.mark.parametrize(
    ("override", "field"),
    [
        ("plate.thickness=0", "plate.thickness"),
        ("plate.thickness=-1e-3", "plate.thickness"),
        ("plate.nu=0.5", "plate.nu"),
        ("plate.nu=-1.0", "plate.nu"),
        ("adhesion.z0=0", "adhesion.z0"),
        ("adhesion.beta=-1e-9", "adhesion.beta"),
        ("adhesion.Ea=-0.01", "adhesion.Ea"),
        ("plate.width=0", "plate.width"),
        ("plate.E=\"hard\"", "plate.E"),
        ("plate.colour=1", "plate.colour"),
        ("initial.profile=linear", "initial.profile"),
        ("edges.start=free", "edges.start"),
        ("scenario=flying", "scenario"),
        ("substrate.periods=1.5", "substrate.periods"),
    ],
)
def test_validation_names_the_key(override, field):
    with pytest.raises(InputError) as info:
        Scene().with_overrides([override])
    assert field in str(info.value)
    assert "\n" not in str(info.value)


def test_unknown_section_and_bad_set_syntax():
    with pytest.raises(InputError, match="platee"):
        Scene.from_dict({"platee": {}})
    with pytest.raises(InputError, match=r"section\.key=value"):
        Scene().with_overrides(["plate.width"])


def test_cavity_outside_plate_is_refused():
    with pytest.raises(InputError, match=r"cavity\[0\]"):
        Scene.from_dict({"cavity": [{"x0": 0.15, "x1": 0.25, "depth": 1e-5}]})
    with pytest.raises(InputError, match=r"cavity\[0\]"):
        Scene.from_dict({"cavity": [{"x0": 0.01, "x1": 0.02, "y0": 0.03, "y1": 0.04}]})


def test_file_errors(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[plate\nE = 1")
    with pytest.raises(InputError, match=r"bad\.toml: syntax"):
        load_scene(bad)
    with pytest.raises(InputError, match=r"missing\.toml"):
        load_scene(tmp_path / "missing.toml")


def test_masks_load_and_rasterise():
    names = list_masks()
    for name in ("tournament_B1", "tournament_B5", "tournament_B6", "triangle",
                 "trench_left", "trench_right"):
        assert name in names
        load_mask(name)
    trench = load_mask("trench_left")
    widths = np.array([r[1] - r[0] for r in trench.rects])
    assert len(widths) == 26
    np.testing.assert_allclose(widths, 100e-6 + 20e-6 * np.arange(26), atol=1e-12)
    right = load_mask("trench_right")
    centres = [(r[0] + r[1]) / 2 for r in right.rects]  # III.4.2: centres 4.98 mm apart
    np.testing.assert_allclose(np.diff(centres), 4.98e-3, atol=1e-12)
    b1 = load_mask("tournament_B1")
    zone1 = [r for r in b1.rects if r[0] == 0.02]
    assert len(zone1) == 5
    np.testing.assert_allclose([r[3] - r[2] for r in zone1], 1e-3, atol=1e-12)
    # Cavity fraction of zone 1 is 5 mm of the 20 mm width on any fine grid.
    s = Scene.from_dict({"cavity": [{"kind": "mask", "file": "tournament_B1", "depth": 1e-5}]})
    x = np.linspace(0.0205, 0.0595, 40)
    y = (np.arange(2000) + 0.5) * 1e-5
    depth = cavity_depth(s, x, y)
    assert (depth > 0).mean() == pytest.approx(5 / 20, abs=2e-3)
    # In 1D only the full-width trenches count.
    s = Scene.from_dict({"plate": {"width": math.inf},
                         "cavity": [{"kind": "mask", "file": "trench_left", "depth": 2e-5}]})
    xs = np.arange(0, 0.2, 1e-5) + 5e-6
    d1 = cavity_depth(s, xs)
    assert (d1 > 0).sum() * 1e-5 == pytest.approx(widths.sum(), rel=0.01)
    assert d1.max() == 2e-5


@pytest.mark.parametrize("override", [
    "adhesion.Ea=0", "adhesion.Ea=nan", "adhesion.Ea=inf", "adhesion.Ea=1e9",
    "adhesion.Ea=10.5", "adhesion.z0=inf", "adhesion.beta=nan", "fluid.eta=0",
    "plate.E=inf", "plate.rho=nan", "plate.length=inf", "plate.width=nan",
    "plate.width=-inf", "substrate.bow=inf", "substrate.amplitude=nan", "gravity.g=inf",
    "run.t_end=inf", "blade.thickness=nan",
])
def test_non_physical_values_are_refused_and_the_override_is_named(override):
    key = override.split("=")[0]
    with pytest.raises(InputError, match=rf"^--set {re.escape(override)}: {re.escape(key)}: "):
        load_scene("thesis_beam", [override])


def test_physical_limits_that_are_accepted():
    assert Scene().with_overrides(["adhesion.Ea=10.0"]).adhesion.Ea == 10.0
    assert Scene().with_overrides(["adhesion.Ea=1e-6"]).adhesion.Ea == 1e-6
    assert Scene().with_overrides(["plate.width=inf"]).plate.is_1d


def test_the_override_that_broke_another_key_is_named():
    with pytest.raises(InputError, match=r"^--set plate.length=1e-4: plate.thickness: "):
        Scene().with_overrides(["adhesion.Ea=0.05", "plate.length=1e-4"])
    with pytest.raises(InputError, match=r"^scene.toml: adhesion.Ea: "):
        Scene.from_dict({"adhesion": {"Ea": 0.0}}, source="scene.toml")
    with pytest.raises(InputError, match=r"^x.toml: experiment\[0\].set adhesion.Ea=0: "):
        Scene().with_overrides(["adhesion.Ea=0"], origin="x.toml: experiment[0].set")


def test_scene_key():
    from bondlab.params import scene_key

    assert scene_key("plate.width", "f") == ("plate", "width")
    for bad, match in (("adhesion.Eaa", "a key of"), ("Ea", "section.key"),
                       ("glue.Ea", "section.key"), ("initial.profile", "numeric")):
        with pytest.raises(InputError, match=match):
            scene_key(bad, "f")
