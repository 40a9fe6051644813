"""The dynamic tier of ``bondlab design``: model choice, front times, record, margin check."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

from bondlab.design import design
from bondlab.design.command import design_scene, with_substrate
from bondlab.design.confirm import DECIDABLE_DRIVE, confirm_margin
from bondlab.design.dynamic import (
    DYNAMIC_BUDGET_S,
    T_END_MAX,
    choose_dynamic,
    has_pattern,
    sensible_t_end,
)
from bondlab.design.front import front_times
from bondlab.design.margin import margin
from bondlab.design.path import BeamPath
from bondlab.design.substrate import Substrate, substrate_of
from bondlab.errors import InputError
from bondlab.laws import velocity_infinite
from bondlab.params import load_scene


def _short_beam():
    """A 4 cm, infinitely wide thesis beam (30 µm opening, as S17B1's): 1D runs in 0.1 s."""
    return load_scene("thesis_beam_1d", ["plate.length=0.04", "blade.thickness=30e-6"])


# -- front times: synthetic fronts with known answers ------------------------------------------
def test_front_times_on_a_synthetic_front_with_a_stall():
    """1 cm/s up to a trench at 10–10.5 mm, 0.3 s stalled at its near edge, then on."""
    v, x1, x2, stall = 0.01, 0.010, 0.0105, 0.3
    t = np.linspace(0.0, 3.0, 30001)
    x = np.where(t < x1 / v, v * t, np.where(t < x1 / v + stall, x1,
                                            x1 + v * (t - x1 / v - stall)))
    x = np.minimum(x, 0.02)
    front = pd.DataFrame({"t_s": t, "x_front_m": x})
    zones = [{"x0_m": 0.0, "x1_m": x1}, {"x0_m": x2, "x1_m": 0.02}]
    feats = [{"x1_m": x1, "x2_m": x2, "width_m": x2 - x1}]
    out = front_times(front, zones, feats, "reached_end")
    assert zones[0]["velocity_m_s"] == pytest.approx(v, rel=1e-3)
    assert zones[1]["velocity_m_s"] == pytest.approx(v, rel=1e-3)
    assert feats[0]["arrival_s"] == pytest.approx(x1 / v, abs=2e-4)
    assert feats[0]["crossing_time_s"] == pytest.approx(stall + (x2 - x1) / v, abs=2e-4)
    assert feats[0]["stall_s"] == pytest.approx(stall, abs=5e-4)
    assert out["time_to_bond_s"] == pytest.approx(3.0)
    stopped = front_times(front[front.t_s < 1.1], zones, feats, "stopped")
    assert stopped["time_to_bond_s"] is None and feats[0]["crossing_time_s"] is None
    assert zones[1]["velocity_m_s"] is None


# -- model choice and run time -----------------------------------------------------------------
def test_model_choice_follows_the_fidelity_table_within_the_budget():
    trench = load_scene("trench_S17B1_4cm")
    assert choose_dynamic(trench)[0] == "1d"  # full-width trenches: the 1D model
    tri = with_substrate(load_scene("triangle_S13B6"), 400e-6, None, None)
    path = BeamPath(tri)
    assert has_pattern(path) and not has_pattern(BeamPath(trench))
    t_end = sensible_t_end(tri, substrate_of(tri), path)
    name, why = choose_dynamic(tri, path=path, t_end=t_end)
    assert name == "1d" and "budget" in why and "2d" in why  # the scene's cost, t_end
    assert float(why.split("run, ")[1].split(" s,")[0]) > DYNAMIC_BUDGET_S
    assert choose_dynamic(tri, path=path, t_end=1.0)[0] == "2d"  # cheap enough: the 2D
    assert choose_dynamic(tri, "2d")[0] == "2d"
    flat = load_scene("thesis_beam")  # its fine zone travels with the front
    assert choose_dynamic(flat, t_end=20.0)[0] == "2d"
    bowed = with_substrate(flat, 300e-6, None, None)  # the zone covers the whole beam
    assert choose_dynamic(bowed, t_end=20.0)[0] == "1d"
    assert choose_dynamic(tri, path=path, expressible=False, t_end=1.0)[0] == "1d"
    with pytest.raises(InputError):
        choose_dynamic(tri, "3d")


def test_sensible_t_end_is_the_law_sweep_with_margin():
    """Flat 1D beam: 1.5 × 2R / v∞ (eq. IV.2), within [1 s, T_END_MAX]."""
    scene = load_scene("thesis_beam_1d")
    a, p = scene.adhesion, scene.plate
    v = float(velocity_infinite(a.Ea, a.z0, scene.fluid.eta, p.D))
    t = sensible_t_end(scene, substrate_of(scene), BeamPath(scene))
    assert t == pytest.approx(1.5 * p.length / v, rel=1e-3)
    bowed = with_substrate(scene, 1e-3, None, None)  # no drive: capped
    assert sensible_t_end(bowed, substrate_of(bowed), BeamPath(bowed)) == T_END_MAX


# -- the record with the dynamic tier ----------------------------------------------------------
def test_record_with_dynamic_tier_on_the_trench_beam(tmp_path):
    rec = design("trench_S17B1_4cm", out=tmp_path / "o", cells_per_zone=1.5)
    json.dumps(rec, allow_nan=False)
    assert rec["model_used"] == "1d" and "fidelity table" in rec["dynamic"]["reason"]
    assert rec["bonds_fully"] is True and rec["verdicts_agree"] is True
    assert rec["disagreement"] is None and rec["screen"]["bonds_fully"] is True
    # the flat 4 cm beam at Ea = 0.054 J/m²: ~2.5 s; the law's sweep without stalls is less
    a, p = load_scene("trench_S17B1_4cm").adhesion, load_scene("trench_S17B1_4cm").plate
    sweep = p.length / float(velocity_infinite(a.Ea, a.z0, 1.8e-5, p.D))
    assert 0.7 * sweep < rec["time_to_bond_s"] < 3.0 * sweep
    assert all(z["velocity_m_s"] > 0 for z in rec["zones"][1:-1])
    feats = rec["features"]
    assert len(feats) == 5 and all(f["crossing_time_s"] > 0 for f in feats)
    assert all(f["stall_s"] >= 0 for f in feats)
    assert feats[-1]["stall_s"] > feats[0]["stall_s"]  # 500 µm stalls longer than 100 µm
    names = sorted(q.name for q in (tmp_path / "o").iterdir())
    assert "front.parquet" in names and "design.png" in names
    assert pd.read_parquet(tmp_path / "o" / "features.parquet")["crossing_time_s"].notna().all()
    assert rec["wall_s"] > 0 and rec["cpu_s"] > 0 and rec["screen_wall_s"] < rec["wall_s"]


@pytest.mark.slow  # two 20 cm runs, one creeping to its stop (~9 s CPU): still run in CI
def test_bow_margin_of_a_uniform_beam_is_confirmed_by_the_simulation():
    """b_max = R² sqrt(Ea/(2D)) (IV.16) within 2 %; the 1D run on the 20 cm beam bonds
    just inside, stops just outside (a uniform beam needs the smallest offset: 5 %).

    (On a 4 cm beam the run 5 % inside stops 1.3 mm from the start, at any resolution:
    with no weight to speak of, a front that has 10 % of Ea left cannot start off the
    pivoted start edge — a start barrier the screen does not model; see the margin
    section of docs/design.md.)"""
    scene = load_scene("thesis_beam_1d")
    R, D, Ea = scene.plate.R, scene.plate.D, scene.adhesion.Ea
    sub = Substrate(shape="bow", R=R, bow=100e-6)
    m = margin("bow", scene, sub, Ea)
    assert m["critical"] == pytest.approx(R**2 * math.sqrt(Ea / (2 * D)), rel=0.02)
    check = confirm_margin("bow", scene, sub, m, model="1d", cells_per_zone=1.5)
    assert check["delta_rel"] == 0.05 and check["decidable_drive_rel"] == DECIDABLE_DRIVE
    assert check["safe"]["value"] < m["critical"] < check["fail"]["value"]
    assert check["safe"]["screen_bonds_fully"] and not check["fail"]["screen_bonds_fully"]
    assert check["confirmed"], check
    assert check["safe"]["status"] == "reached_end" and check["fail"]["status"] == "stopped"


def test_screen_only_and_the_undecided_run():
    rec = design_scene(_short_beam(), screen_only=True)
    assert rec["model_used"] == "screen" and rec["time_to_bond_s"] is None
    assert "dynamic" not in rec
    short = design_scene(_short_beam(), dynamic="1d", cells_per_zone=1.5, t_end=0.2)
    assert short["dynamic"]["status"] == "t_end" and short["dynamic"]["bonds_fully"] is None
    assert short["bonds_fully"] is True  # the screen's verdict stands, unconfirmed
    assert short["verdicts_agree"] is False and "undecided" in short["disagreement"]


def test_out_with_a_2d_front_draws_its_isochrones_and_writes_the_lines(tmp_path):
    """A synthetic 2D run (the front on three rows) through --out's writer: no simulation."""
    from bondlab.design.dynamic import DynamicResult
    from bondlab.design.figures import ISOCHRONES, draw_isochrones, write_design_outputs
    from bondlab.design.record import add_dynamic, design_record
    from bondlab.design.screen import screen
    from bondlab.sim.driver import Resolution

    scene = with_substrate(load_scene("triangle_S13B6"), 400e-6, None, None)
    res = screen(scene, substrate_of(scene))
    t = np.linspace(0.0, 10.0, 101)
    y = np.array([0.0, 0.01, 0.02])
    stop = res.verdict.stop_x  # 149.7 mm: where the screen stops it (record.STOP_AGREE_M)
    v = stop / 8.3
    x = np.minimum(v * t, stop)  # reaches the stop at 8.3 s, then stays: a stop
    lines = pd.DataFrame({"t_s": np.repeat(t, 3), "y_m": np.tile(y, t.size),
                          "x_front_m": np.repeat(x, 3) - np.tile([0.002, 0.0, 0.002],
                                                                 t.size)})
    front = pd.DataFrame({"t_s": t, "x_front_m": x})
    dyn = DynamicResult("2d", "test", "stopped", front, 10.0, 1.0, 1.0,
                        Resolution(1e-4), lines)
    rec = add_dynamic(design_record(res, scene.name), res, dyn, False)
    assert rec["model_used"] == "2d" and rec["stop_x_m"] == pytest.approx(stop)
    assert rec["disagreement"] is None and rec["verdicts_agree"]  # both stop, same x
    assert rec["zones"][0]["velocity_m_s"] == pytest.approx(v, rel=1e-6)
    far = DynamicResult("2d", "test", "stopped", front.assign(
        x_front_m=np.minimum(front["x_front_m"], stop - 0.02)), 10.0, 1.0, 1.0,
        Resolution(1e-4), lines)
    apart = add_dynamic(design_record(res, scene.name), res, far, False)
    assert not apart["verdicts_agree"]
    assert f"x = {(stop - 0.02) * 1e3:.1f} mm" in apart["disagreement"]
    assert "more than 5 mm apart" in apart["disagreement"]
    from matplotlib.figure import Figure

    ax = Figure().subplots()
    times = draw_isochrones(ax, dyn, 0.02)
    assert len(times) == ISOCHRONES and times[0] == pytest.approx(1.0)
    assert len(ax.lines) == ISOCHRONES + 1  # the isochrones and the stop marker
    files = write_design_outputs(res, scene, rec, tmp_path, dyn)
    assert {p.name for p in files} >= {"design.png", "front.parquet", "lines.parquet"}
    back = pd.read_parquet(tmp_path / "lines.parquet")
    assert len(back) == 3 * t.size and set(back.columns) == {"t_s", "y_m", "x_front_m"}
