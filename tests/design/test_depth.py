"""The depth margin: where the plate reaches a cavity's floor (bondlab.design.floor)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from bondlab.design import design, screen, substrate_of
from bondlab.design.command import design_scene, load_target, with_substrate
from bondlab.design.confirm import confirm_margin
from bondlab.design.floor import bonded_path, floor_checks, scaled_depths
from bondlab.design.margin import margin
from bondlab.design.trench import RANGE_BETAS, gravity_sag
from bondlab.params import Cavity, Scene

THESIS = Scene()
D, R, BETA = THESIS.plate.D, THESIS.plate.R, THESIS.adhesion.beta
Q = -THESIS.G  # ρ g tw, eq. II.4


def _trench(x1=0.10, width=3e-3, depth=0.75e-6) -> Scene:
    cav = Cavity(kind="rect", x0=x1, x1=x1 + width, depth=depth)
    return dataclasses.replace(THESIS, name="trench", cavities=(cav,))


def _on(scene, bow=None, waviness=None):
    return with_substrate(scene, bow, waviness, None)


# -- the floor checks: closed forms ----------------------------------------------------------
def test_a_trench_on_a_dome_is_shut_at_n_beta():
    """On a dome with |κ| = 2b/R² > q L²/(2D) (0.06 > 0.015 1/m), the cantilever from the
    near edge rises from the surface at once: min δ = δ(0) = 0 and p* = 3β exactly."""
    sc = _on(_trench(), bow=300e-6)
    (c,) = floor_checks(sc, substrate_of(sc))
    assert 2 * 300e-6 / R**2 > Q * (2 * R - 0.10) ** 2 / (2 * D)
    assert c.kind == "trench" and c.sag_m == 0.0
    assert c.reach_m == pytest.approx(RANGE_BETAS * BETA, rel=1e-12)
    assert not c.bonded_shut  # 0.75 µm deep


def test_a_trench_on_a_flat_substrate_reaches_down_by_the_weights_sag():
    """Flat: δ(ξ) = −w_q(ξ), deepest at the far edge: p* = 3β + w_q(ℓ) (IV.4: the
    clamped-free plate under its weight)."""
    (c,) = floor_checks(_trench(), substrate_of(_trench()))
    ell, L = 3e-3, 2 * R - 0.10
    sag = float(gravity_sag(ell, L, Q, D))
    assert sag == pytest.approx(Q * L**2 * ell**2 / (4 * D), rel=0.05)  # ℓ ≪ L
    assert c.sag_m == pytest.approx(sag, rel=1e-9)
    assert c.reach_m == pytest.approx(3 * BETA + sag, rel=1e-9)


def test_roof_sag_is_the_strip_bound_of_the_shorter_span():
    """Triangle (enclosed, 18 mm wide at its base, 140 mm long): the clamped strip
    q c⁴/(384 D) across y; a stripe that ends on a free long edge: the cantilever q c⁴/(8D)."""
    tri = load_target("triangle")
    (c,) = floor_checks(tri, substrate_of(tri))
    assert c.kind == "roof"
    assert c.sag_m == pytest.approx(Q * 0.018**4 / (384 * D), rel=1e-9)
    assert c.sag_m == pytest.approx(0.817e-9, rel=1e-3)
    edge = dataclasses.replace(THESIS, cavities=(Cavity(kind="rect", x0=0.05, x1=0.09,
                                                        y0=0.0, y1=2e-3, depth=1e-6),))
    (e,) = floor_checks(edge, substrate_of(edge))
    assert e.sag_m == pytest.approx(Q * 2e-3**4 / (8 * D), rel=1e-9)


def test_a_cavity_within_the_adhesion_range_is_bondable_surface():
    """20 nm < 3β: the trench is no trench, the triangle's wc is the full width."""
    sc = scaled_depths(_on(_trench(), bow=300e-6), 20e-9 / 0.75e-6)
    path = bonded_path(sc, substrate_of(sc))
    assert path.trenches() == [] and path.floors[0].bonded_shut
    res = screen(sc, substrate_of(sc))
    assert res.verdict.bonds_fully and len(res.shut) == 1 and not res.trenches
    tri = scaled_depths(load_target("triangle"), 25e-9 / 10e-6)
    np.testing.assert_array_equal(bonded_path(tri, substrate_of(tri)).bonded_width(
        np.array([0.1, 0.169])), [0.02, 0.02])


# -- the margin ------------------------------------------------------------------------------
def test_depth_margin_of_a_stopping_trench_is_n_beta():
    """The 3 mm trench on a 300 µm bow stops the front (gap 204 nm > 3β); only a trench
    shallower than p* = 3β = 30 nm lets it through: bisected to 1e-6."""
    sc = _on(_trench(), bow=300e-6)
    m = margin("depth", sc, substrate_of(sc), sc.adhesion.Ea)
    assert m["parameter"] == "cavity.depth" and m["value"] == 0.75e-6
    assert m["critical"] == pytest.approx(RANGE_BETAS * BETA, rel=1e-5)
    assert m["margin"] == pytest.approx(30e-9 - 0.75e-6, rel=1e-5) and m["margin"] < 0
    assert m["margin_rel"] == pytest.approx(m["margin"] / 0.75e-6)


def test_depth_margin_of_the_triangle_is_the_roofs_reach():
    """Triangle on 400 µm: stops at 128.9 mm (Eac < El); bonded shut (p ≤ 3β + q c⁴/(384D)
    = 30.82 nm) it is the flat beam, El = 2 D b²/R⁴ = 17.8 mJ/m² < Ea (IV.16): it bonds."""
    rec = design("triangle", bow=400e-6, margin="depth", screen_only=True)
    crit = 3 * BETA + Q * 0.018**4 / (384 * D)
    assert not rec["bonds_fully"] and rec["floors"][0]["reach_m"] == pytest.approx(crit)
    assert rec["margin"]["critical"] == pytest.approx(crit, rel=1e-5)
    assert rec["margin"]["margin"] == pytest.approx(crit - 10e-6, rel=1e-5)
    assert 2 * D * 400e-6**2 / R**4 < rec["Ea_J_m2"]


@pytest.mark.parametrize(("bow", "why"), [(150e-6, "bonds fully"),
                                          (700e-6, "every cavity bonded shut")])
def test_no_depth_margin_when_no_depth_flips_it(bow, why):
    """Bonds fully (shallower only bonds more, deeper changes nothing), or stops even
    bonded shut (the flat beam at 700 µm: El = 54 mJ/m² > Ea = 40 mJ/m², IV.16)."""
    sc = _on(load_target("triangle"), bow=bow)
    m = margin("depth", sc, substrate_of(sc), sc.adhesion.Ea)
    assert m["critical"] is None and m["margin"] is None and why in m["reason"]


@pytest.mark.slow  # two coarse 1D runs, ~4 s CPU: still run in CI
def test_depth_margin_confirmation_says_why_the_simulation_cannot_confirm_it():
    """Fail side (5 % deeper than 3β): screen and simulation both stop at the trench.
    Safe side (5 % shallower): the screen bonds the trench shut, the simulator has no
    adhesion on a floor (Matt = 0 in a cavity at any depth) and stops: reported as the
    model's limit, ``confirmed`` False — never hidden."""
    sc = _on(_trench(), bow=300e-6)
    sub = substrate_of(sc)
    m = margin("depth", sc, sub, sc.adhesion.Ea)
    check = confirm_margin("depth", sc, sub, m, model="1d", cells_per_zone=1.5)
    assert check["safe"]["value"] < m["critical"] < check["fail"]["value"]
    assert check["safe"]["screen_bonds_fully"] and check["safe"]["screen_cavities_shut"] == 1
    assert not check["fail"]["screen_bonds_fully"]
    assert check["fail"]["status"] == "stopped"
    assert check["fail"]["stop_x_m"] == pytest.approx(0.100, abs=5e-3)
    assert check["safe"]["status"] == "stopped" and not check["confirmed"]
    assert "safe side" in check["unconfirmed_cause"]
    assert "no adhesion on a cavity floor" in check["unconfirmed_cause"]
    assert "fail side" not in check["unconfirmed_cause"]


@pytest.mark.slow  # one coarse 1D run, ~2 s CPU
def test_a_shut_trench_is_a_reported_disagreement():
    sc = scaled_depths(_on(_trench(), bow=300e-6), 20e-9 / 0.75e-6)
    rec = design_scene(sc, dynamic="1d", cells_per_zone=1.5)
    assert rec["screen"]["bonds_fully"] and rec["dynamic"]["bonds_fully"] is False
    assert not rec["verdicts_agree"] and "bonded shut" in rec["disagreement"]
    assert any("bonded shut" in n for n in rec["notes"])
    assert math.isfinite(rec["dynamic"]["stop_x_m"])

