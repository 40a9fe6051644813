"""The static energy screen of ``bondlab design``: closed forms, limits and the record."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pandas as pd
import pytest

from bondlab.design import Substrate, design, screen, substrate_of
from bondlab.design.command import load_target, with_substrate
from bondlab.design.margin import margin
from bondlab.design.path import BeamPath
from bondlab.design.spacer import BENCH, SCENE, outcome, spacer_bands
from bondlab.design.trench import RANGE_BETAS, check_trench, gravity_sag
from bondlab.errors import InputError
from bondlab.laws import bow_elastic_energy, spacer_elastic_energy
from bondlab.masks import cavity_depth
from bondlab.params import Cavity, Gravity, Scene, load_scene
from bondlab.params import Substrate as SceneSubstrate
from bondlab.sim.problem import substrate_profile

THESIS = Scene()
D, R, W = THESIS.plate.D, THESIS.plate.R, THESIS.plate.width


def _bow(b, R=R):
    return Substrate(shape="bow", R=R, bow=b)


def _trench_scene(x1, x2, g=9.81, **plate):
    plate = dataclasses.replace(THESIS.plate, **plate)
    cav = Cavity(kind="rect", x0=x1, x1=x2, depth=0.75e-6)
    return dataclasses.replace(THESIS, plate=plate, gravity=Gravity(g=g), cavities=(cav,))


# -- elastic cost: El = D κ²/2 is the thesis's closed forms -----------------------------------
def test_bow_cost_is_bending_energy_of_the_bow_curvature():
    b = 250e-6
    sub = _bow(b)
    x = np.linspace(0.0, 2 * R, 11)
    kappa = 2.0 * b / R**2  # eq. II.17: s'' = −2b/R²
    np.testing.assert_allclose(sub.curvature(x), -kappa, rtol=1e-12)
    np.testing.assert_allclose(sub.elastic_energy(x, D), 0.5 * D * kappa**2, rtol=1e-12)
    np.testing.assert_allclose(sub.elastic_energy(x, D), bow_elastic_energy(b, R, D),
                               rtol=1e-12)  # eq. IV.16


def test_spacer_cost_is_bending_energy_and_eq_IV15():
    sub = Substrate(shape="spacer", R=R, bow=200e-6, Rb=0.09, x_spacer=0.09)
    x = np.linspace(0.0, 0.09, 101)
    np.testing.assert_allclose(sub.elastic_energy(x, D),
                               spacer_elastic_energy(x, 200e-6, 0.09, D), rtol=1e-12)
    np.testing.assert_allclose(sub.elastic_energy(x, D), 0.5 * D * sub.curvature(x) ** 2,
                               rtol=1e-12)
    assert float(sub.elastic_energy(0.0, D)) == pytest.approx(0.0608, abs=1e-4)  # §4
    assert float(sub.elastic_energy(0.15, D)) == 0.0  # flat after the spacer (the scene's)


def test_waviness_cost_is_D_a2_k4_sin2_over_2():
    a, n = 5e-6, 2
    sub = Substrate(shape="sinusoid", R=R, amplitude=a, periods=n)
    k = n * math.pi / R
    x = np.linspace(0.0, 2 * R, 97)
    np.testing.assert_allclose(sub.elastic_energy(x, D),
                               0.5 * D * a**2 * k**4 * np.sin(k * x - math.pi) ** 2,
                               rtol=1e-12, atol=1e-18)


@pytest.mark.parametrize("sub", [SceneSubstrate("bow", bow=3e-5),
                                 SceneSubstrate("sinusoid", amplitude=5e-6, periods=3),
                                 SceneSubstrate("spacer", bow=2e-4, spacer_length=0.09)])
def test_substrate_is_the_simulators(sub):
    """Height and slope are the simulator's; the curvature is the slope's derivative."""
    scene = dataclasses.replace(THESIS, substrate=sub)
    mine = substrate_of(scene)
    x = np.linspace(0.0, 2 * R, 4001)
    s, s_x = substrate_profile(scene, x)
    np.testing.assert_allclose(mine.height(x), s, rtol=0, atol=1e-15)
    np.testing.assert_allclose(mine.slope(x), s_x, rtol=0, atol=1e-15)
    smooth = np.abs(x - 0.09) > 2e-4  # the spacer's curvature jumps at x = Rb
    d2 = np.gradient(s_x, x)[1:-1]
    kap = mine.curvature(x)[1:-1]
    scale = np.abs(kap).max()
    np.testing.assert_allclose(d2[smooth[1:-1]], kap[smooth[1:-1]], rtol=0, atol=1e-4 * scale)


# -- bonded width: exact, and the simulator's rasterisation agrees -----------------------------
@pytest.mark.parametrize("name", ["triangle_S13B6", "tournament_S2B5_z1"])
def test_bonded_width_matches_the_rasterised_cavities(name):
    scene = load_scene(name)
    path = BeamPath(scene)
    x = np.linspace(0.001, 0.199, 37)
    ny = 4000
    y = (np.arange(ny) + 0.5) * W / ny
    raster = (cavity_depth(scene, x, y) == 0.0).sum(axis=0) * (W / ny)
    np.testing.assert_allclose(path.bonded_width(x), raster, rtol=0, atol=4 * W / ny)


def test_triangle_bonded_width_is_linear_from_vertex_to_base():
    path = BeamPath(load_scene("triangle_S13B6"))
    x = np.array([0.01, 0.03, 0.065, 0.1, 0.135, 0.1699999, 0.18])
    expected = np.where((x >= 0.03) & (x < 0.17), W - 0.018 * (x - 0.03) / 0.14, W)
    np.testing.assert_allclose(path.bonded_width(x), expected, rtol=0, atol=1e-9)


def test_trenches_found_on_the_4cm_beam():
    path = BeamPath(load_scene("trench_S17B1_4cm"))
    widths = [b - a for a, b in path.trenches()]
    np.testing.assert_allclose(widths, [100e-6, 160e-6, 200e-6, 300e-6, 500e-6], atol=1e-12)


# -- verdicts ----------------------------------------------------------------------------------
def test_flat_beam_bonds_fully():
    for target in ("thesis_beam", "triangle", "tournament_S8B6_z3", "trench_S17B1_4cm"):
        rec = design(target, screen_only=True)
        assert rec["bonds_fully"] is True, target
        assert rec["stop_x_m"] is None and rec["stop_cause"] is None


def test_big_bow_on_a_flat_beam_stops_where_the_weight_no_longer_relieves_it():
    """El = 1.1 Ea: without weight no start; with it, the free plate's weight relieves the
    curvature jump, D (κ − q L²/(2D))²/2 with L = 2R − x, until that reaches Ea."""
    b = 1.05 * R**2 * math.sqrt(THESIS.adhesion.Ea / (2 * D))  # El = 1.1 Ea everywhere
    weightless = dataclasses.replace(THESIS, gravity=Gravity(g=0.0))
    v = screen(weightless, _bow(b)).verdict
    assert v.stop_x == 0.0 and v.kind == "energy" and "(bow)" in v.cause
    q, kappa = -THESIS.G, 2 * b / R**2
    L = math.sqrt(2 * D * (kappa - math.sqrt(2 * THESIS.adhesion.Ea / D)) / q)
    v = screen(THESIS, _bow(b)).verdict
    assert v.stop_x == pytest.approx(2 * R - L, abs=1e-6) and v.kind == "energy"


def test_front_cost_relief_limits():
    sub = _bow(300e-6)
    x = np.linspace(0.0, 2 * R, 9)
    np.testing.assert_allclose(sub.front_cost(x, D), sub.elastic_energy(x, D), rtol=1e-12)
    kappa, q = 2 * 300e-6 / R**2, 16.0
    expected = 0.5 * D * np.maximum(kappa - q * (2 * R - x) ** 2 / (2 * D), 0.0) ** 2
    np.testing.assert_allclose(sub.front_cost(x, D, q, 2 * R), expected, rtol=1e-12)
    assert float(sub.front_cost(2 * R, D, q, 2 * R)) == pytest.approx(
        float(bow_elastic_energy(300e-6, R, D)), rel=1e-12)  # no relief at the far edge
    spacer = Substrate(shape="spacer", R=R, bow=200e-6, Rb=0.09, x_spacer=0.09)
    xs = np.linspace(0.0, 0.04, 5)  # κ > 0 near the clamp: the plate meets it ahead
    np.testing.assert_allclose(spacer.front_cost(xs, D, q, 2 * R),
                               spacer.elastic_energy(xs, D), rtol=1e-12)


@pytest.mark.parametrize("b", [200e-6, 300e-6, 400e-6, 600e-6])
def test_triangle_stop_where_bow_cost_exceeds_apparent_energy(b):
    """Stop where D (2b/R² − q (2R − x)²/(2D))²/2 = Ea·wc(x)/w, wc linear from 20 mm
    (x = 30 mm) to 2 mm (170 mm)."""
    from scipy.optimize import brentq

    scene = load_scene("triangle_S13B6")
    Ea, q, kappa = scene.adhesion.Ea, -scene.G, 2 * b / R**2

    def wc(x):
        return W - 0.018 * (x - 0.03) / 0.14 if 0.03 <= x < 0.17 else W

    def f(x):
        return Ea * wc(x) / W - 0.5 * D * max(kappa - q * (2 * R - x) ** 2 / (2 * D), 0) ** 2

    res = screen(scene, _bow(b))
    xs = np.linspace(0.0, 0.1699, 2000)
    if all(f(x) >= 0 for x in xs) and all(f(x) >= 0 for x in np.linspace(0.17, 0.2, 50)):
        assert res.verdict.bonds_fully
        return
    i = next(i for i, x in enumerate(xs) if f(x) < 0)
    x_star = brentq(f, xs[i - 1], xs[i], xtol=1e-10)
    assert res.verdict.stop_x == pytest.approx(x_star, abs=1e-6)
    assert float(res.path.bonded_width(res.verdict.stop_x)) == pytest.approx(wc(x_star),
                                                                           abs=1e-6)


def test_waviness_stop_at_first_x_where_cost_exceeds_Ea():
    a, n = 60e-6, 2
    k = n * math.pi / R
    El_max = 0.5 * D * a**2 * k**4
    Ea = THESIS.adhesion.Ea
    assert El_max > Ea
    sub = Substrate(shape="sinusoid", R=R, amplitude=a, periods=n)
    x_star = math.asin(math.sqrt(Ea / El_max)) / k  # sin²(kx − π) = sin²(kx)
    v = screen(THESIS, sub).verdict
    assert v.stop_x == pytest.approx(x_star, abs=1e-6)
    assert "(waviness)" in v.cause
    small = Substrate(shape="sinusoid", R=R, amplitude=0.9 * a * math.sqrt(Ea / El_max),
                      periods=n)
    assert screen(THESIS, small).verdict.bonds_fully


# -- the trench re-bond criterion -----------------------------------------------------------
@pytest.mark.parametrize("q", [0.0, 16.57])
@pytest.mark.parametrize("ell", [100e-6, 1e-3, 10e-3])
def test_flat_substrate_always_rebonds(q, ell):
    t = check_trench(0.05, 0.05 + ell, Substrate(), length=0.2, D=D, q=q, beta=10e-9)
    assert t.substrate_drop_m == 0.0 and t.gap_m <= 0.0 and t.rebonds


def test_trench_gap_on_a_bow_is_the_closed_form():
    """A parabola falls below its tangent by b ℓ²/R²; the weight pulls it down by w_q."""
    b, x1, ell, q = 300e-6, 0.049, 2e-3, 16.57
    t = check_trench(x1, x1 + ell, _bow(b), length=0.2, D=D, q=q, beta=10e-9)
    L = 0.2 - x1
    sag = q * ell**2 * (6 * L**2 - 4 * L * ell + ell**2) / (24 * D)
    assert t.substrate_drop_m == pytest.approx(b * ell**2 / R**2, rel=1e-9)
    assert t.gravity_sag_m == pytest.approx(sag, rel=1e-12)
    assert t.gap_m == pytest.approx(b * ell**2 / R**2 - sag, rel=1e-9)
    assert t.range_m == pytest.approx(RANGE_BETAS * 10e-9)


def test_large_waviness_stops_at_a_trench_on_a_crest_and_not_in_a_trough():
    a, n, ell = 200e-6, 2, 500e-6
    k = n * math.pi / R
    sub = Substrate(shape="sinusoid", R=R, amplitude=a, periods=n)
    crest = (math.pi / 2 + math.pi) / k  # s = a sin(kx − π) = +a: concave, tangent above
    trough = (math.pi / 2) / k  # s = −a: convex, the tangent dips into the substrate
    kw = dict(length=0.2, D=D, q=16.57, beta=10e-9)
    assert not check_trench(crest - ell / 2, crest + ell / 2, sub, **kw).rebonds
    assert check_trench(trough - ell / 2, trough + ell / 2, sub, **kw).rebonds
    weak = Substrate(shape="sinusoid", R=R, amplitude=a * 1e-3, periods=n)
    assert check_trench(crest - ell / 2, crest + ell / 2, weak, **kw).rebonds


def test_screen_stops_at_a_trench_the_plate_cannot_cross():
    b = 300e-6  # El = 10 mJ/m² < Ea: the energy alone would let the front through
    wide, narrow = _trench_scene(0.049, 0.051), _trench_scene(0.0495, 0.0505)
    v = screen(wide, _bow(b)).verdict
    assert v.kind == "trench" and v.stop_x == pytest.approx(0.049, abs=1e-12)
    assert "adhesion range after the trench" in v.cause
    assert screen(narrow, _bow(b)).verdict.bonds_fully
    assert screen(wide, Substrate()).verdict.bonds_fully  # flat: always re-bonds


def test_gravity_sag_is_the_cantilever_formula_at_the_tip():
    L, q = 0.1, 16.57
    assert float(gravity_sag(L, L, q, D)) == pytest.approx(q * L**4 / (8 * D), rel=1e-12)


# -- margins -------------------------------------------------------------------------------
@pytest.mark.parametrize("Ea", [0.02, 0.04, 0.07])
def test_bow_margin_of_a_flat_uniform_beam_is_the_closed_form(Ea):
    b_max = R**2 * math.sqrt(Ea / (2 * D))  # El = Ea (eq. IV.16)
    m = margin("bow", THESIS, _bow(30e-6), Ea)
    assert m["critical"] == pytest.approx(b_max, rel=0.02)
    assert m["critical"] == pytest.approx(b_max, rel=1e-5)
    assert m["margin"] == pytest.approx(b_max - 30e-6, rel=1e-4)


def test_Ea_margin_of_a_bowed_beam_is_the_closed_form():
    b = 200e-6
    m = margin("Ea", THESIS, _bow(b), 0.04)
    assert m["critical"] == pytest.approx(2 * D * b**2 / R**4, rel=1e-5)
    assert m["margin"] > 0 and m["margin_rel"] == pytest.approx(m["margin"] / 0.04)


def test_depth_margin_needs_a_cavity():
    m = margin("depth", THESIS, _bow(1e-4), 0.04)  # tests/design/test_depth.py: with one
    assert m["critical"] is None and m["margin"] is None and "no cavity" in m["reason"]


def test_Ea_margin_is_null_when_a_trench_stops_the_front_at_any_Ea():
    m = margin("Ea", _trench_scene(0.049, 0.051), _bow(300e-6), 0.04)
    assert m["critical"] is None and "reason" in m


def test_triangle_bow_margin_is_set_by_the_base():
    """The narrowest bonded width (2 mm at the base, x = 170 mm) decides: Ea·wc/w =
    D (2b/R² − q L²/(2D))²/2, L = 30 mm of free plate beyond it."""
    rec = design("triangle", bow=400e-6, margin="bow", screen_only=True)
    q = -THESIS.G
    b_max = 0.5 * R**2 * (math.sqrt(2 * 0.04 * 0.1 / D) + q * 0.03**2 / (2 * D))
    assert rec["margin"]["critical"] == pytest.approx(b_max, rel=1e-5)
    assert rec["margin"]["margin"] < 0  # 400 µm stops it


# -- the record and the command --------------------------------------------------------------
def test_record_keys_units_and_nulls():
    rec = design("model/masks/triangle.toml", bow=400e-6, screen_only=True)
    for key in ("bonds_fully", "stop_x_m", "stop_cause", "time_to_bond_s", "zones",
                "features", "margin", "model_used", "wall_s"):
        assert key in rec
    assert rec["model_used"] == "screen" and rec["bonds_fully"] is False
    assert rec["time_to_bond_s"] is None and rec["margin"] is None
    assert all(z["velocity_m_s"] is None for z in rec["zones"])
    assert [round(z["x0_m"], 9) for z in rec["zones"]] == [0.0, 0.03, 0.17]
    assert rec["wall_s"] > 0
    json.dumps(rec, allow_nan=False)
    feats = design("trench_S17B1_4cm", screen_only=True)["features"]
    assert len(feats) == 5 and all(f["crossing_time_s"] is None for f in feats)
    assert all(f["rebonds"] for f in feats)


def test_out_writes_the_picture_and_tables(tmp_path):
    rec = design("trench_S17B1_4cm", waviness="2e-6,1", out=tmp_path / "o",
                 screen_only=True)
    names = sorted(p.name for p in (tmp_path / "o").iterdir())
    assert names == ["design.png", "features.csv", "features.parquet", "path.csv",
                     "path.parquet", "zones.csv", "zones.parquet"]
    feats = pd.read_parquet(tmp_path / "o" / "features.parquet")
    assert len(feats) == 5 and feats["crossing_time_s"].isna().all()
    path = pd.read_csv(tmp_path / "o" / "path.csv")
    assert path["wc_m"].min() == 0.0 and len(rec["files"]) == 7


def test_targets_and_options():
    assert load_target("triangle").cavities[0].kind == "mask"
    assert load_target("thesis_beam").cavities == ()
    scene = with_substrate(load_target("S17B3_H350"), 200e-6, None, 0.05)
    assert scene.substrate.shape == "spacer" and scene.substrate.bow == 200e-6
    assert scene.adhesion.Ea == 0.05
    assert with_substrate(THESIS, None, "5e-6,3", None).substrate.periods == 3
    for kwargs in ({"bow": 1e-4, "waviness": "1e-6,2"}, {"waviness": "1e-6"},
                   {"waviness": "a,2"}, {"bow": -1e-6}, {"Ea": 0.0}, {"margin": "speed"}):
        with pytest.raises(InputError):
            design("thesis_beam", **kwargs)
    with pytest.raises(InputError):
        design("no_such_scene_or_mask")


# -- the S17B3 spacer experiment -------------------------------------------------------------
def test_S17B3_scenes_and_the_no_start_threshold():
    """Scene geometry: El(0) = 18 b² D / Rb⁴ (IV.15) > Ea means no start at all."""
    scene = load_scene("S17B3_H500")
    assert scene.substrate.shape == "spacer" and scene.adhesion.Ea == 0.030
    b0 = 0.09**2 * math.sqrt(0.030 / (18 * D))
    bands = spacer_bands(scene, SCENE, H_values=(3 * b0 * 0.999,), samples=3)
    # b = H/3 is just under b0: it starts; b = 2H/3 and H do not
    assert bands["outcome"].tolist()[0] != "no start (x = 0)"
    assert bands["outcome"].tolist()[1:] == ["no start (x = 0)"] * 2
    bench = spacer_bands(scene, BENCH, H_values=(200e-6,), samples=5)
    assert set(bench["outcome"]) <= {"bonds fully", "no start (x = 0)",
                                     "stops before the spacer", "stops after the spacer"}
    assert outcome(None, 0.085) == "bonds fully" and outcome(0.1, 0.085).endswith("after "
                                                                                "the spacer")
