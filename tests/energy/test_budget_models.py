"""The energy budget of every beam model: two different wafers (eq. I.3) and one wafer on a
rigid one (eq. II.11), against the symmetric pair, closed forms and finite differences."""

import math

import numpy as np
import pytest
from typer.testing import CliRunner

from bondlab._validate import ARGUMENT
from bondlab.cli import app
from bondlab.energy import Material, adhesion_energy, energy_budget
from bondlab.errors import InputError

TB, TW, L = 310e-6, 725e-6, 0.0625
GLASS = Material("glass", E=70e9, nu=0.22)


def _u(r, name):
    return float(r.table.set_index("input").loc[name, "u"])


def test_nominal_energy_is_adhesion_energy_for_every_model():
    cases = [({"rigid": True}, {"rigid": True}),
             ({"tw2": 500e-6}, {"tw2": 500e-6}),
             ({"material2": GLASS, "tw2": 1.1e-3}, {"material2": GLASS, "tw2": 1.1e-3})]
    for budget_kw, energy_kw in cases:
        r = energy_budget("rss", L=L, **budget_kw)
        assert r.energy == pytest.approx(adhesion_energy(L, TB, TW, "thesis", **energy_kw),
                                         rel=1e-15)


def test_two_identical_wafers_are_the_symmetric_pair_with_independent_thicknesses():
    sym = energy_budget("linear", L=L)
    two = energy_budget("linear", L=L, tw2=TW)
    assert two.energy == pytest.approx(sym.energy, rel=1e-14)
    # each thickness carries half the tw³ exponent: 1.5 + 1.5 = 3 in the worst case
    assert two.u_rel == pytest.approx(sym.u_rel, rel=1e-12)
    rss = energy_budget("rss", L=L, tw2=TW)
    d = 5e-6
    closed = math.sqrt(0.01**2 + 2 * (1.5 * d / TW) ** 2 + (2 * d / TB) ** 2
                       + (4 * 0.7e-3 / L) ** 2)
    assert rss.u_rel == pytest.approx(closed, rel=1e-12)
    assert list(rss.table["input"]) == ["Ee", "tw", "tw2", "tb", "L"]


def test_rigid_is_twice_the_pair_with_the_same_relative_budget():
    sym = energy_budget("rss")
    rig = energy_budget("rss", rigid=True)
    assert rig.energy / sym.energy == pytest.approx(2.0, rel=1e-14)  # II.11 / I.3
    assert rig.u_rel == pytest.approx(sym.u_rel, rel=1e-12)  # the same exponents
    assert rig.diagnostics["model"] == "rigid"


def test_two_wafer_sensitivities_are_the_derivatives():
    tw2 = 1.1e-3
    r = energy_budget("rss", L=L, tw2=tw2, material2=GLASS)
    c = r.table.set_index("input")["sensitivity"]
    h = 1e-6

    def e(tw=TW, t2=tw2, tb=TB, length=L, s1=1.0, s2=1.0):
        m1 = Material("thesis", E=160e9 * s1, nu=0.29)
        m2 = Material("glass", E=70e9 * s2, nu=0.22)
        return adhesion_energy(length, tb, tw, m1, tw2=t2, material2=m2)

    fd = {
        "Ee": (e(s1=1 + h) - e(s1=1 - h)) / (2 * h * 160e9 / (1 - 0.29**2)),
        "Ee2": (e(s2=1 + h) - e(s2=1 - h)) / (2 * h * GLASS.plate_modulus),
        "tw": (e(tw=TW * (1 + h)) - e(tw=TW * (1 - h))) / (2 * h * TW),
        "tw2": (e(t2=tw2 * (1 + h)) - e(t2=tw2 * (1 - h))) / (2 * h * tw2),
        "tb": (e(tb=TB * (1 + h)) - e(tb=TB * (1 - h))) / (2 * h * TB),
        "L": (e(length=L * (1 + h)) - e(length=L * (1 - h))) / (2 * h * L),
    }
    for name, value in fd.items():
        assert c[name] == pytest.approx(value, rel=1e-7), name
    assert _u(r, "Ee2") == pytest.approx(0.01 * GLASS.plate_modulus, rel=1e-15)


@pytest.mark.parametrize("kw", [{"rigid": True}, {"tw2": 1.1e-3, "material2": GLASS}])
def test_monte_carlo_agrees_with_rss_for_small_uncertainties(kw):
    rss = energy_budget("rss", L=L, **kw)
    mc = energy_budget("mc", L=L, draws=100_000, seed=1, **kw)
    assert mc.energy == rss.energy
    # first order is exact to O(u²): 4 % relative spread → a few 0.1 % difference, and the
    # standard error of a std from 1e5 draws is 0.22 %
    assert mc.u == pytest.approx(rss.u, rel=0.02)
    for name in rss.table["input"]:
        mc_row = float(mc.table.set_index("input").loc[name, "contribution_rel"])
        rss_row = float(rss.table.set_index("input").loc[name, "contribution_rel"])
        assert mc_row == pytest.approx(rss_row, rel=0.03, abs=2e-4), name


@pytest.mark.parametrize(("kwargs", "field"), [
    ({"rigid": True, "tw2": 500e-6}, "rigid"),
    ({"rigid": True, "correction": True}, "correction"),
    ({"tw2": 500e-6, "correction": True}, "correction"),
    ({"method": "mc", "tw2": 500e-6, "models": [("thesis", False)]}, "models"),
    ({"tw2": -1e-6}, "tw2"),
    ({"tw2": 500e-6, "tw2_u": -1e-6}, "tw2_u"),
    ({"method": "mc", "tw2": 500e-6, "tw2_u": 300e-6, "draws": 1000}, "tw2_u"),
    ({"method": "mc", "material2": GLASS, "Ee_u_rel": 0.5, "draws": 1000}, "Ee_u_rel"),
])
def test_bad_model_inputs_name_the_argument(kwargs, field):
    with pytest.raises(InputError) as info:
        energy_budget(**kwargs)
    assert (info.value.source, info.value.field) == (ARGUMENT, field)


def test_library_errors_name_fields_and_the_cli_names_flags():
    # the library names the argument; the command line reports the flag it came from
    with pytest.raises(InputError) as info:
        energy_budget("gum")
    assert str(info.value).startswith("argument: method: ")
    res = CliRunner().invoke(app, ["energy", "--tb", "310e-6", "--length", "0.06", "--budget",
                                   "gum"])
    assert res.exit_code == 2
    assert res.stderr.strip() == ("error: --budget: method: expected one of ['linear', 'rss',"
                                  " 'mc'], got 'gum'")
    res = CliRunner().invoke(app, ["energy", "--tb", "310e-6", "--length", "0.06", "--b", "-1"])
    assert res.stderr.strip() == "error: --b: b: expected a non-negative number in m, got -1.0"
    assert np.isfinite(energy_budget("rss", rigid=True).u)
