"""Tests of bondlab.energy.budget: thesis worst case, GUM RSS, Monte Carlo."""

import math

import numpy as np
import pytest

from bondlab.energy import energy_budget
from bondlab.errors import InputError

# thesis section III.3.2 inputs are the defaults of energy_budget
THESIS_REL = 0.01 + 3 * 5 / 725 + 2 * 5 / 310 + 4 * 0.7 / 62.5


def test_thesis_linear_worst_case():
    r = energy_budget("linear")
    assert r.u_rel == pytest.approx(THESIS_REL, rel=1e-12)
    # the thesis prints 10.7 %: the formula gives 10.775 %, i.e. 10.7 % to the printed
    # digit (truncated); the two differ by 0.075 percentage points
    assert math.floor(1000 * r.u_rel) / 10 == 10.7
    assert abs(100 * r.u_rel - 10.7) < 0.08
    t = r.table.set_index("input")
    assert list(r.table.columns) == ["input", "value", "u", "sensitivity", "contribution_rel"]
    assert t.loc["Ee", "contribution_rel"] == pytest.approx(0.01, rel=1e-12)
    assert t.loc["tw", "contribution_rel"] == pytest.approx(3 * 5 / 725, rel=1e-12)
    assert t.loc["tb", "contribution_rel"] == pytest.approx(2 * 5 / 310, rel=1e-12)
    dl = t.loc[["Lc", "a", "b"], "contribution_rel"].sum()
    assert dl == pytest.approx(4 * 0.7 / 62.5, rel=1e-12)
    assert t["contribution_rel"].sum() == pytest.approx(r.u_rel, rel=1e-12)
    assert t.loc["Lc", "sensitivity"] == pytest.approx(-4 * r.energy / 62.5e-3, rel=1e-12)


def test_rss_formula():
    r = energy_budget("rss")
    uL = math.sqrt(0.5**2 + 0.15**2 + 0.05**2) / 62.5
    expected = math.sqrt(0.01**2 + (3 * 5 / 725) ** 2 + (2 * 5 / 310) ** 2 + (4 * uL) ** 2)
    assert r.u_rel == pytest.approx(expected, rel=1e-12)
    assert r.interval[1] - r.energy == pytest.approx(r.energy - r.interval[0], rel=1e-12)
    assert r.interval[1] - r.energy == pytest.approx(1.959964 * r.u, rel=1e-6)


def test_rss_and_mc_agree_when_near_linear():
    rss = energy_budget("rss")
    mc = energy_budget("mc", draws=200_000, seed=1)
    assert mc.energy == rss.energy
    assert mc.u_rel == pytest.approx(rss.u_rel, rel=0.03)
    for a, b in zip(rss.rows(), mc.rows(), strict=True):
        assert a["input"] == b["input"]
        assert b["contribution_rel"] == pytest.approx(a["contribution_rel"], rel=0.03)
    # percentile interval close to the normal one
    assert mc.interval[0] == pytest.approx(rss.interval[0], rel=0.01)
    assert mc.interval[1] == pytest.approx(rss.interval[1], rel=0.01)


def test_mc_is_seeded():
    a = energy_budget("mc", draws=100_000, seed=7)
    b = energy_budget("mc", draws=100_000, seed=7)
    c = energy_budget("mc", draws=100_000, seed=8)
    assert a.u == b.u and a.interval == b.interval
    assert a.u != c.u


def test_mc_interval_asymmetric_for_large_length_uncertainty():
    # ΔL/L ≈ 8 %: E ∝ L⁻⁴ stretches the upper tail
    r = energy_budget("mc", Lc_u=5e-3, draws=200_000, seed=3)
    med = r.diagnostics["median_J_m2"]
    upper, lower = r.interval[1] - med, med - r.interval[0]
    assert upper / lower > 1.3
    assert r.diagnostics["mean_J_m2"] > r.energy
    rss = energy_budget("rss", Lc_u=5e-3)
    assert rss.interval[1] < r.interval[1]  # the linear interval misses the long tail


def test_mc_model_choice_as_systematic_term():
    models = [("si100-110", False), ("si100-110", True), ("thesis", False)]
    r = energy_budget("mc", material="si100-110", models=models, draws=100_000, seed=2)
    plain = energy_budget("mc", material="si100-110", draws=100_000, seed=2)
    rows = {row["input"]: row for row in r.rows()}
    assert "model" in rows and rows["model"]["value"] is None
    assert rows["model"]["contribution_rel"] > 0.01
    assert r.u > plain.u
    assert r.diagnostics["models"] == ["si100-110/plain", "si100-110/corrected",
                                       "thesis/plain"]


def test_budget_with_L_and_correction():
    r = energy_budget("rss", L=0.0625, L_u=0.7e-3, material="si100-110", correction=True)
    assert [row["input"] for row in r.rows()] == ["Ee", "tw", "tb", "L"]
    t = r.table.set_index("input")
    # with the correction, E depends on tw also through L + χ tw
    assert t.loc["tw", "sensitivity"] < 3 * r.energy / 725e-6
    # numerical check of the analytic sensitivities
    for name, kw, h in [("tw", "tw", 1e-8), ("L", "L", 1e-7), ("tb", "tb", 1e-8)]:
        base = {"tw": 725e-6, "L": 0.0625, "tb": 310e-6}
        up = dict(base, **{kw: base[kw] + h})
        dn = dict(base, **{kw: base[kw] - h})
        fd = (energy_budget("linear", material="si100-110", correction=True, **up).energy
              - energy_budget("linear", material="si100-110", correction=True, **dn).energy
              ) / (2 * h)
        assert t.loc[name, "sensitivity"] == pytest.approx(fd, rel=1e-5)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"method": "gum"}, "method"),
        ({"method": "mc", "draws": 10}, "draws"),
        ({"tb": -1e-6}, "tb"),
        ({"tb_u": -1e-6}, "tb_u"),
        ({"Lc": 0.0}, "Lc"),
        ({"L": 1e-4}, "tb"),
        ({"Lc": None}, "L"),
        ({"material": "nope"}, "material"),
        ({"level": 1.5}, "level"),
        ({"method": "mc", "tw_u": 400e-6, "draws": 1000}, "tw_u"),
    ],
)
def test_bad_budget_inputs(kwargs, field):
    with pytest.raises(InputError) as info:
        energy_budget(**kwargs)
    assert info.value.field == field


def test_rows_are_json_ready():
    import json

    r = energy_budget("mc", models=[("thesis", False), ("thesis", True)], draws=1000)
    json.dumps(r.rows(), allow_nan=False)
    assert np.isfinite(r.u)
