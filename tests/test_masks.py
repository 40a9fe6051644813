"""The mask and scene library against the thesis's numbers (docs/physics.md §6).

Tournament beams B1-B3, B5-B7 (III.4.2, table IV.3), the S13B6 triangle, the trench
designs and the bundled scenes of the thesis's runs; the weighting rule of the 2D law
(docs/physics.md §4) against a hand calculation.
"""

import itertools
import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from bondlab.cli import app
from bondlab.errors import InputError
from bondlab.masks import (
    TOURNAMENT_EA,
    TOURNAMENT_SAMPLES,
    cavity_depth,
    load_mask,
    stripe_cavities,
    tournament_scene_name,
    weighting_rule,
    zone_law_velocity,
)
from bondlab.params import Scene, load_scene

W = 0.02  # beam width, m
MM = 1e-3
#: III.4.2: (count, cavity width in mm) of zones 1-3 and the cavity surface ratio. Zones 2
#: and 3 of B2, B3, B7 follow from zone 1 by the doubling rule.
TOURNAMENT = {
    "B1": ([(5, 1.0), (10, 0.5), (20, 0.25)], 0.25),
    "B2": ([(10, 1.0), (20, 0.5), (40, 0.25)], 0.50),
    "B3": ([(14, 1.0), (28, 0.5), (56, 0.25)], 0.70),
    "B5": ([(2.5, 2.0), (5, 1.0), (10, 0.5)], 0.25),
    "B6": ([(5, 2.0), (10, 1.0), (20, 0.5)], 0.50),
    "B7": ([(7, 2.0), (14, 1.0), (28, 0.5)], 0.70),
}
#: Table IV.3 as our (garbled) copy reads it: number of cavities, cavity width (mm), wi (mm).
TABLE_IV3 = {
    "B1": ((5, 10, 20), (1, 0.5, 0.25), (3, 2, 1.5)),
    "B5": ((2.5, 5, 10), (2, 1, 0.5), (6, 4, 3)),
    "B6": ((5, 10, 20), (2, 1, 0.5), (2, 1, 0.5)),
}
#: wi entries of table IV.3 that the even layout at pitch w/n does NOT reproduce, with the
#: widest strip that layout gives (mm); documented in the mask files.
WI_NOT_REPRODUCED = {("B1", 2): 1.5, ("B1", 3): 0.75, ("B5", 2): 3.0, ("B5", 3): 1.5}
TOL = 1e-12  # m: the layouts are exact up to rounding


def _fine_y(step=2e-6):
    return (np.arange(round(W / step)) + 0.5) * step


@pytest.mark.parametrize("beam", sorted(TOURNAMENT))
def test_tournament_zones_match_the_thesis(beam):
    zones, ratio = TOURNAMENT[beam]
    mask = load_mask(f"tournament_{beam}")
    assert mask.width == W
    assert [z.zone for z in mask.zones] == [1, 2, 3]
    for z, (n, c_mm) in zip(mask.zones, zones, strict=True):
        c = c_mm * MM
        assert z.count == n and z.cavity_width == pytest.approx(c, abs=TOL)
        assert z.x1 - z.x0 == pytest.approx(0.04, abs=TOL)  # 40 mm zones along x
        assert len(z.stripes) == math.ceil(n)
        widths = np.array([y1 - y0 for y0, y1 in z.stripes])
        assert widths.sum() == pytest.approx(ratio * W, abs=TOL)  # surface ratio
        assert widths.sum() / c == pytest.approx(n, abs=1e-9)  # n whole cavities' worth
        whole = np.isclose(widths, c, atol=TOL, rtol=0)
        assert whole.sum() == math.floor(n)  # a half cavity only where n is not whole
        # even pitch w/n between the cavity centres (whole stripes)
        centres = np.array([(y0 + y1) / 2 for (y0, y1), ok in zip(z.stripes, whole,
                                                                   strict=True) if ok])
        np.testing.assert_allclose(np.diff(centres), W / n, atol=TOL, rtol=0)
        assert z.stripes[0][0] >= 0.0 and z.stripes[-1][1] <= W
        # bonded strips between cavities: pitch - cavity width; wi is the widest strip
        inner = np.diff([y for s in z.stripes for y in s])[1::2]
        np.testing.assert_allclose(inner, W / n - c, atol=TOL, rtol=0)
        assert z.wi == pytest.approx(max(z.bonded_strips), abs=TOL)
        assert sum(z.bonded_strips) == pytest.approx((1 - ratio) * W, abs=TOL)
        # the rasterised zone has the same surface ratio (independent of Zone's sums)
        s = Scene.from_dict({"cavity": [{"kind": "mask", "file": f"tournament_{beam}",
                                         "depth": 1e-5}]})
        depth = cavity_depth(s, np.array([0.5 * (z.x0 + z.x1)]), _fine_y())
        assert (depth > 0).mean() == pytest.approx(ratio, abs=1e-3)
    # zones in order along the 200 mm beam, not overlapping
    ext = [(z.x0, z.x1) for z in mask.zones]
    assert ext[0][0] >= 0.0 and ext[-1][1] <= 0.2
    assert all(a[1] <= b[0] for a, b in itertools.pairwise(ext))
    # the cavity count doubles and the width halves from zone to zone
    assert [z.count for z in mask.zones] == [zones[0][0] * k for k in (1, 2, 4)]


def test_b5_has_a_half_cavity_at_one_long_edge_only():
    z1 = load_mask("tournament_B5").zone(1)
    # centres at 4, 12, 20 mm: 3-5, 11-13 and the half cavity 19-20 mm
    np.testing.assert_allclose(np.array(z1.stripes) / MM, [[3, 5], [11, 13], [19, 20]],
                               atol=1e-9)
    np.testing.assert_allclose(np.array(z1.bonded_strips) / MM, [3, 6, 6], atol=1e-9)
    mirrored = sorted((W - y1, W - y0) for y0, y1 in z1.stripes)
    assert not np.allclose(mirrored, z1.stripes, atol=1e-6)  # no symmetry about y = w/2
    for beam in ("B1", "B6"):  # whole counts are symmetric about y = w/2
        for z in load_mask(f"tournament_{beam}").zones:
            mirrored = sorted((W - y1, W - y0) for y0, y1 in z.stripes)
            np.testing.assert_allclose(mirrored, z.stripes, atol=1e-9)


@pytest.mark.parametrize("beam", sorted(TABLE_IV3))
def test_table_iv3_rows(beam):
    counts, cavity_mm, wi_mm = TABLE_IV3[beam]
    mask = load_mask(f"tournament_{beam}")
    for k, z in enumerate(mask.zones):
        assert z.count == counts[k]
        assert max(y1 - y0 for y0, y1 in z.stripes) == pytest.approx(cavity_mm[k] * MM, abs=TOL)
        key = (beam, z.zone)
        if key in WI_NOT_REPRODUCED:
            # the garbled table's value is not what the even layout gives: say so exactly
            assert z.wi == pytest.approx(WI_NOT_REPRODUCED[key] * MM, abs=TOL)
            assert abs(z.wi - wi_mm[k] * MM) > 0.2 * MM
        else:
            assert z.wi == pytest.approx(wi_mm[k] * MM, abs=TOL)


def test_triangle_bonded_width_falls_from_20_to_2_mm_from_the_vertex():
    tri = load_mask("triangle")
    assert tri.rects == () and len(tri.polygons) == 1
    xs, ys = tri.polygons[0]
    x_vertex, x_base = min(xs), max(xs)
    assert x_base - x_vertex == pytest.approx(0.14, abs=TOL)  # 140 mm height
    base = sorted(y for x, y in zip(xs, ys, strict=True) if x == x_base)
    assert base[1] - base[0] == pytest.approx(0.018, abs=TOL)  # 18 mm base
    apex = [y for x, y in zip(xs, ys, strict=True) if x == x_vertex]
    assert apex == [pytest.approx(W / 2, abs=TOL)]  # the vertex meets the front first
    s = Scene.from_dict({"cavity": [{"kind": "mask", "file": "triangle", "depth": 11e-6}]})
    step = 2e-6
    x = np.array([x_vertex - 1e-3, x_vertex + 1e-3, x_vertex + 0.07, x_base - 1e-3,
                  x_base + 1e-3])
    wc = W - (cavity_depth(s, x, _fine_y(step)) > 0).sum(axis=0) * step
    expected = np.clip(W - 0.018 * (x - x_vertex) / 0.14, None, W)
    expected[-1] = W  # past the base: flat
    np.testing.assert_allclose(wc, expected, atol=2 * step, rtol=0)
    assert wc[1] > 0.0198 and wc[3] < 0.0022  # 20 mm at the vertex, 2 mm at the base


@pytest.mark.parametrize(("name", "w0", "dw", "pitch", "last"), [
    ("trench_left", 100e-6, 20e-6, 4.99e-3, 600e-6),
    ("trench_right", 200e-6, 40e-6, 4.98e-3, 1200e-6),
])
def test_trench_designs(name, w0, dw, pitch, last):
    rects = load_mask(name).rects
    assert len(rects) == 26
    widths = np.array([r[1] - r[0] for r in rects])
    np.testing.assert_allclose(widths, w0 + dw * np.arange(26), atol=TOL, rtol=0)
    assert widths[-1] == pytest.approx(last, abs=TOL)
    centres = np.array([(r[0] + r[1]) / 2 for r in rects])
    np.testing.assert_allclose(np.diff(centres), pitch, atol=TOL, rtol=0)
    assert all(math.isinf(r[2]) and r[2] < 0 and math.isinf(r[3]) and r[3] > 0 for r in rects)
    assert centres[-1] + widths[-1] / 2 < 0.2  # on the 200 mm beam


def _scene_names():
    return [tournament_scene_name(s, z) for s, _, _ in TOURNAMENT_SAMPLES for z in (1, 2, 3)]


def test_the_15_tournament_scenes_are_their_zones_over_the_whole_length():
    names = _scene_names()
    assert len(set(names)) == 15
    for sample, mask_name, depth in TOURNAMENT_SAMPLES:
        mask = load_mask(mask_name)
        for z in (1, 2, 3):
            scene = load_scene(tournament_scene_name(sample, z))
            assert scene.adhesion.Ea == pytest.approx(TOURNAMENT_EA, abs=1e-12)
            assert TOURNAMENT_EA == pytest.approx(0.035 + 0.024, abs=1e-12)
            assert scene.plate == Scene().plate  # the thesis beam, table II.2
            want = stripe_cavities(mask.zone(z), scene.plate.length, depth)
            got = [{k: getattr(c, k) for k in ("kind", "x0", "x1", "y0", "y1", "depth")}
                   for c in scene.cavities]
            assert got == want  # exactly the mask's zone, x = 0 ... 2R
    depths = {s: d for s, _, d in TOURNAMENT_SAMPLES}
    assert depths == {"S2B5": 6.5e-6, "S3B1": 4.8e-6, "S3B6": 4.8e-6, "S8B1": 19.5e-6,
                      "S8B6": 19.5e-6}


def test_triangle_and_trench_scenes():
    tri = load_scene("triangle_S13B6")
    assert tri.adhesion.Ea == pytest.approx(0.046 + 0.024, abs=1e-12)
    [cav] = tri.cavities
    assert (cav.kind, cav.file, cav.depth) == ("mask", "triangle", 11e-6)
    tr = load_scene("trench_S17B1_4cm")
    assert tr.plate.length == 0.04 and tr.adhesion.Ea == pytest.approx(0.054, abs=1e-12)
    widths = [c.x1 - c.x0 for c in tr.cavities]
    np.testing.assert_allclose(widths, [100e-6, 160e-6, 200e-6, 300e-6, 500e-6], atol=TOL)
    centres = [(c.x0 + c.x1) / 2 for c in tr.cavities]
    np.testing.assert_allclose(np.diff(centres), 5e-3, atol=TOL)
    assert all(c.depth == 0.75e-6 and c.y0 == -math.inf and c.y1 == math.inf
               for c in tr.cavities)


@pytest.mark.parametrize("name", [*_scene_names(), "triangle_S13B6", "trench_S17B1_4cm"])
def test_every_new_scene_runs_through_bondlab_laws(name):
    res = CliRunner().invoke(app, ["laws", name, "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["scene"] == name and out["v2D_m_s"] > 0


def test_weighting_rule_by_hand():
    # B6 zone 3: 20 x 0.5 mm at pitch 1 mm: wi = 0.5 mm, wc = 10 mm, Eac = 0.059 / 2.
    # IV.6 by hand with D = 5.5476 J, z0 = 50 nm, eta = 1.85e-5 Pa s:
    # 7.7029 + 63.7838 + 528.1607 = 599.65 mm/s
    scene = load_scene("tournament_S8B6_z3")
    z = load_mask("tournament_B6").zone(3)
    rule = weighting_rule(z, scene.adhesion.Ea)
    assert rule.wi_m == pytest.approx(0.5e-3, abs=TOL)
    assert rule.wc_m == pytest.approx(10e-3, abs=TOL)
    assert rule.Eac_J_m2 == pytest.approx(0.0295, abs=1e-12)
    assert zone_law_velocity(z, scene) == pytest.approx(0.59965, rel=1e-4)
    # B5 zone 1: wi = 6 mm (the widest of 3, 6, 6), wc = 15 mm, Eac = 0.04425:
    # 12.787 + 7.973 + 4.9713 = 25.731 mm/s
    z = load_mask("tournament_B5").zone(1)
    rule = weighting_rule(z, TOURNAMENT_EA)
    assert (rule.wi_m, rule.wc_m) == (pytest.approx(6e-3, abs=TOL), pytest.approx(15e-3, abs=TOL))
    assert rule.Eac_J_m2 == pytest.approx(0.04425, abs=1e-12)
    assert zone_law_velocity(z, load_scene("tournament_S2B5_z1")) == pytest.approx(
        0.025731, rel=1e-4)


def test_bad_stripe_tables_are_one_line_errors(tmp_path):
    head = 'name = "bad"\nwidth = 0.02\n'
    cases = {
        "[[stripes]]\nzone = 1\nx0 = 0.0\nx1 = 0.04\ncount = 5\ncavity_width = 0.004\n":
            r"stripes\[0\]\.count/cavity_width",
        "[[stripes]]\nzone = 0\nx0 = 0.0\nx1 = 0.04\ncount = 5\ncavity_width = 0.001\n":
            r"stripes\[0\]\.zone",
        "[[stripes]]\nzone = 1\nx0 = 0.04\nx1 = 0.0\ncount = 5\ncavity_width = 0.001\n":
            r"stripes\[0\]\.x0/x1",
        "[[stripes]]\nzone = 1\nx0 = 0.0\nx1 = 0.04\ncount = 5\n": r"stripes\[0\]\.cavity_width",
        ("[[stripes]]\nzone = 1\nx0 = 0.0\nx1 = 0.04\ncount = 5\ncavity_width = 0.001\n"
         "[[stripes]]\nzone = 1\nx0 = 0.05\nx1 = 0.09\ncount = 5\ncavity_width = 0.001\n"):
            r"stripes\.zone",
    }
    for i, (body, field) in enumerate(cases.items()):
        p = tmp_path / f"bad{i}.toml"
        p.write_text(head + body)
        with pytest.raises(InputError, match=field) as info:
            load_mask(p)
        assert "\n" not in str(info.value) and str(p) in str(info.value)
    with pytest.raises(InputError, match="zone"):
        load_mask("tournament_B1").zone(4)


def test_old_rect_masks_with_zone_keys_still_load(tmp_path):
    p = tmp_path / "old.toml"
    p.write_text('name = "old"\nrect = [\n'
                 '  { x0 = 0.02, x1 = 0.06, y0 = 0.0025, y1 = 0.0035, zone = 1 },\n'
                 '  { x0 = 0.02, x1 = 0.06, y0 = 0.006, y1 = 0.007, zone = 1 },\n]\n')
    mask = load_mask(p)
    assert mask.rects == ((0.02, 0.06, 0.0025, 0.0035), (0.02, 0.06, 0.006, 0.007))
    assert mask.zones == () and mask.width == W
