"""The screen's two-plate cost (bondlab.design.substrate, a deformable bottom wafer): the
bonded pair's common curvature κ = D_b κ_s/(D + D_b) stores D D_b/(D + D_b) κ_s²/2."""

from __future__ import annotations

import math

import pytest

from bondlab.design import substrate_of
from bondlab.design.command import DEFORMABLE_NOTE, design_scene, with_substrate
from bondlab.design.margin import margin
from bondlab.design.substrate import pair_factor
from bondlab.params import load_scene

WEIGHTLESS = ["gravity.g=0", "substrate.deformable=true"]


def _beam(support: str, *extra: str):
    return load_scene("thesis_beam_1d").with_overrides(
        [*WEIGHTLESS, f"substrate.support={support}", *extra])


def test_two_identical_free_wafers_store_half_the_rigid_cost():
    sc = with_substrate(_beam("free"), 600e-6, None, None)
    sub = substrate_of(sc)
    assert sub.pair_factor == pytest.approx(0.5, rel=1e-12)
    D, R = sc.plate.D, sc.plate.R
    El = float(sub.elastic_energy(0.05, D))
    assert El == pytest.approx(0.5 * 2 * D * 600e-6**2 / R**4, rel=1e-12)  # ½ of IV.16


def test_bow_margin_of_a_free_pair_is_the_flat_beam_closed_form_with_d_eff():
    """El = 2 D_eff b²/R⁴ = Ea at b* = R² sqrt(Ea / (2 D_eff)), D_eff = D/2: √2 × the
    rigid bottom's margin."""
    sc = with_substrate(_beam("free"), 600e-6, None, None)
    Ea, D, R = sc.adhesion.Ea, sc.plate.D, sc.plate.R
    m = margin("bow", sc, substrate_of(sc), Ea)
    assert m["critical"] == pytest.approx(R**2 * math.sqrt(Ea / D), rel=2e-3)
    rigid = load_scene("thesis_beam_1d").with_overrides(["gravity.g=0"])
    rigid = with_substrate(rigid, 600e-6, None, None)
    m_rigid = margin("bow", rigid, substrate_of(rigid), Ea)
    assert m["critical"] / m_rigid["critical"] == pytest.approx(math.sqrt(2.0), rel=3e-3)


def test_a_stiffer_bottom_wafer_takes_less_of_the_curvature():
    """t_b = 2 tw: D_b = 8 D, the pair stores 8/9 of the rigid bottom's cost."""
    sc = _beam("free", "substrate.thickness=1450e-6")
    assert pair_factor(sc) == pytest.approx(8.0 / 9.0, rel=1e-12)


@pytest.mark.parametrize("support", ["clamped", "spacer"])
def test_a_clamped_bottom_wafer_is_charged_the_clamped_two_plate_cost(support):
    sc = with_substrate(_beam(support), 700e-6, None, None)
    assert pair_factor(sc) == 1.0
    assert substrate_of(sc).clamped is not None
    rec = design_scene(sc, screen_only=True)
    assert DEFORMABLE_NOTE in rec["notes"] and "bondlab.design.clamped" in DEFORMABLE_NOTE
    assert rec["bonds_fully"] is False  # 700 µm > the clamped pair's margin (424 µm)
    assert "clamped_bottom" in rec["substrate"]
