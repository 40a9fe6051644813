"""Tests of bondlab.energy.dcb: closed forms, orthotropic silicon, fringe offset, χ."""

import math

import matplotlib
import numpy as np
import pytest
from scipy.integrate import solve_bvp

from bondlab.energy import (
    MATERIALS,
    Material,
    adhesion_energy,
    apparent_energy,
    crack_length_correction,
    energy_from_fringes,
    energy_series,
    fringe_offset,
    opening_profile,
    orthotropic_constants,
    plot_energy_series,
    unbonded_length,
)
from bondlab.errors import InputError

matplotlib.use("Agg")

TB = 310e-6
TW = 725e-6
LAM = 1.1e-6


# ---- orthotropic constants from C11/C12/C44 ---------------------------------------------


def test_orthotropic_si_100_110():
    c = orthotropic_constants(165.7e9, 63.9e9, 79.6e9)
    assert c.E11 == pytest.approx(169.1e9, abs=0.1e9)
    assert c.E22 == pytest.approx(c.E11, rel=1e-12)  # [1-10] is equivalent to [110]
    assert c.nu12 == pytest.approx(0.0622, abs=0.0005)
    assert c.E33 == pytest.approx(130.1e9, abs=0.1e9)  # = 1/S11 along [001]
    assert c.G13 == pytest.approx(79.6e9, rel=1e-12)  # = C44 for a rotation about [001]
    assert c.nu13 == pytest.approx(0.362, abs=0.001)


def test_orthotropic_cube_axes_and_isotropic_limit():
    C11, C12, C44 = 165.7e9, 63.9e9, 79.6e9
    cube = orthotropic_constants(C11, C12, C44, beam=(1, 0, 0))
    S11 = (C11 + C12) / ((C11 - C12) * (C11 + 2 * C12))
    assert cube.E11 == pytest.approx(1 / S11, rel=1e-12)
    assert cube.G13 == pytest.approx(C44, rel=1e-12)
    # isotropic crystal (C44 = (C11 - C12)/2): the same E in every direction
    iso = orthotropic_constants(C11, C12, (C11 - C12) / 2, beam=(1, 2, 0))
    assert iso.E11 == pytest.approx(iso.E33, rel=1e-12)
    assert iso.G13 == pytest.approx(iso.E11 / (2 * (1 + iso.nu12)), rel=1e-12)


def test_si_material_is_built_from_cubic_constants():
    m = MATERIALS["si100-110"]
    c = orthotropic_constants()
    assert (m.E, m.nu, m.E_thickness, m.G13) == (c.E11, c.nu12, c.E33, c.G13)


def test_isotropic_130_underestimates_by_17_percent():
    ortho, iso = MATERIALS["si100-110"], MATERIALS["si-iso130"]
    e_o = adhesion_energy(0.0625, TB, TW, ortho)
    e_i = adhesion_energy(0.0625, TB, TW, iso)
    # plate moduli 141.1 GPa vs 169.8 GPa: 16.9 % lower energy for the same L
    assert 1 - e_i / e_o == pytest.approx(0.169, abs=0.005)


def test_chi_si_and_thesis():
    assert crack_length_correction("si100-110") == pytest.approx(0.63, abs=0.002)
    assert crack_length_correction("thesis") == pytest.approx(0.662, abs=0.002)


# ---- independent check of χ: Timoshenko arm on a Winkler foundation -----------------------


def _winkler_chi(E11, E33, G13, *, a=30.0, shear=True):
    """χ from the compliance of a Timoshenko (or Euler) arm on a Winkler foundation.

    Non-dimensional (h = 1, width = 1, P = 1). Free arm 0 < x < a loaded at x = 0; bonded
    part on springs k = E33/(h/2) (the other half-thickness of the arm, Kanninen's
    model). State [w, θ, M, Q]: w' = θ + Q/(κ G A), θ' = M/EI, M' = −Q, Q' = k w.
    Compliance C = 8 (a + χ)³ / E11 defines χ.
    """
    EI = E11 / 12.0
    kGA = 5.0 / 6.0 * G13 if shear else math.inf
    k = 2.0 * E33
    lb = 12.0 / (k / (4 * EI)) ** 0.25

    def f(t, y):
        _w1, t1, m1, q1, w2, t2, m2, q2 = y
        return np.vstack([
            (t1 + q1 / kGA) * a, m1 / EI * a, -q1 * a, 0.0 * q1,
            (t2 + q2 / kGA) * lb, m2 / EI * lb, -q2 * lb, k * w2 * lb,
        ])

    def bc(ya, yb):
        return np.array([ya[2], ya[3] - 1.0, yb[6], yb[7],
                         yb[0] - ya[4], yb[1] - ya[5], yb[2] - ya[6], yb[3] - ya[7]])

    t = np.linspace(0.0, 1.0, 101)
    sol = solve_bvp(f, bc, t, np.zeros((8, t.size)), tol=1e-7, max_nodes=20000)
    assert sol.success
    C = 2.0 * abs(sol.sol(0.0)[0])
    return (C * E11 / 8.0) ** (1.0 / 3.0) - a


def test_chi_against_beam_on_elastic_foundation():
    si = MATERIALS["si100-110"]
    E11, E33, G13 = si.E / 1e9, si.E_thickness / 1e9, si.G13 / 1e9
    chi_w = crack_length_correction(si)
    chi_euler = _winkler_chi(E11, E33, G13, shear=False)
    chi_timo = _winkler_chi(E11, E33, G13, shear=True)
    # Euler beam on Winkler springs has the closed form (E11/(6 E33))^(1/4) (Kanninen)
    assert chi_euler == pytest.approx((E11 / (6 * E33)) ** 0.25, rel=1e-3)
    # What agrees: magnitude within 10 % of the Euler-Winkler value (0.68 vs 0.63) and
    # within 35 % of the Timoshenko-Winkler value (0.82: this simple foundation has no
    # shear coupling, so adding shear only to the arm overestimates the root rotation).
    assert chi_w == pytest.approx(chi_euler, rel=0.10)
    assert chi_w == pytest.approx(chi_timo, rel=0.35)
    assert chi_euler < chi_timo
    # What matters for energies: at L = 62.5 mm the two corrected energies differ by < 1.5 %
    L = 62.5e-3
    ratio = ((L + chi_timo * TW) / (L + chi_w * TW)) ** 4
    assert abs(ratio - 1) < 0.015


def test_chi_trend_with_shear_modulus():
    # both models: a softer transverse shear modulus gives a longer effective crack
    E11, E33 = 169.1, 130.1
    g_values = [40.0, 79.6, 160.0]
    chi_num = [_winkler_chi(E11, E33, g) for g in g_values]
    chi_w = [crack_length_correction(Material("x", E=E11 * 1e9, nu=0.06,
                                              E_thickness=E33 * 1e9, G13=g * 1e9))
             for g in g_values]
    assert np.all(np.diff(chi_num) < 0)
    assert np.all(np.diff(chi_w) < 0)


# ---- beam formulas --------------------------------------------------------------------------


def test_identical_two_wafer_and_rigid_forms():
    L = 0.0625
    Ee = MATERIALS["thesis"].plate_modulus
    e_sym = adhesion_energy(L, TB, TW, "thesis")
    assert e_sym == pytest.approx(3 * Ee * TW**3 * TB**2 / (16 * L**4), rel=1e-14)
    # I.3 with the same wafer twice is the identical-wafer formula
    assert adhesion_energy(L, TB, TW, "thesis", tw2=TW) == pytest.approx(e_sym, rel=1e-14)
    # II.11: one wafer on a rigid one = 9 D tb² / (2 L⁴), twice the symmetric value
    D = Ee * TW**3 / 12
    e_rig = adhesion_energy(L, TB, TW, "thesis", rigid=True)
    assert e_rig == pytest.approx(9 * D * TB**2 / (2 * L**4), rel=1e-14)
    assert e_rig == pytest.approx(2 * e_sym, rel=1e-14)
    # I.3 with a very stiff second wafer tends to the rigid case
    e_stiff = adhesion_energy(L, TB, TW, "thesis", tw2=100 * TW)
    assert e_stiff == pytest.approx(e_rig, rel=1e-5)
    # II.12 inverts II.11
    L12 = (9 / 2) ** 0.25 * TB**0.5 * D**0.25 / e_rig**0.25
    assert L12 == pytest.approx(L, rel=1e-12)


def test_correction_lowers_energy():
    e0 = adhesion_energy(0.0625, TB, TW, "si100-110")
    e1 = adhesion_energy(0.0625, TB, TW, "si100-110", correction=True)
    chi = crack_length_correction("si100-110")
    assert e1 / e0 == pytest.approx((0.0625 / (0.0625 + chi * TW)) ** 4, rel=1e-12)


def test_apparent_energy():
    assert apparent_energy(0.08, 0.005, 0.02) == pytest.approx(0.02)
    with pytest.raises(InputError):
        apparent_energy(0.08, 0.03, 0.02)


# ---- opening profile and fringe offset ------------------------------------------------------


@pytest.mark.parametrize("L", [0.02, 0.0625, 0.1])
def test_fringe_offset_exact_root_and_small_gap_limit(L):
    a = fringe_offset(L, TB, LAM)
    assert float(opening_profile(a, L, TB)) == pytest.approx(LAM / 4, rel=1e-12)
    approx = L * math.sqrt(LAM / (6 * TB))
    u0 = math.sqrt(LAM / (6 * TB))
    # next term of the series: a/L = u0 + u0²/6 + ...
    assert a / approx - 1 == pytest.approx(u0 / 6, rel=0.05)
    assert abs(a / approx - 1) < 0.01


def test_fringe_offset_converges_to_sqrt_law():
    L = 0.05
    ratios = [fringe_offset(L, tb, LAM) / (L * math.sqrt(LAM / (6 * tb)))
              for tb in (1e-4, 1e-3, 1e-2)]
    assert np.all(np.diff(ratios) < 0)
    assert ratios[-1] == pytest.approx(1.0, abs=1e-3)


def test_higher_fringes_and_correction():
    L = 0.0625
    s = [fringe_offset(L, TB, LAM, order=k) for k in range(5)]
    assert np.all(np.diff(s) > 0)
    for k, sk in enumerate(s):
        assert float(opening_profile(sk, L, TB)) == pytest.approx((2 * k + 1) * LAM / 4,
                                                                  rel=1e-12)
    chi_h = 0.63 * TW
    a_corr = fringe_offset(L, TB, LAM, chi_h=chi_h)
    assert a_corr < s[0]
    assert float(opening_profile(a_corr, L, TB, chi_h=chi_h)) == pytest.approx(LAM / 4,
                                                                              rel=1e-12)


def test_unbonded_length_self_consistent():
    L, a = unbonded_length(60e-3, TB, b=1e-3, wavelength=LAM)
    assert L == pytest.approx(60e-3 + a + 1e-3, rel=1e-15)
    assert a == pytest.approx(fringe_offset(L, TB, LAM), rel=1e-10)
    assert a == pytest.approx(1.5e-3, abs=0.05e-3)  # thesis: a ≈ 1.5 mm for L ≈ 62 mm
    L2, a2 = unbonded_length(60e-3, TB, b=1e-3, a=1.5e-3)
    assert (L2, a2) == (pytest.approx(62.5e-3), 1.5e-3)


def test_energy_from_fringes_paths_agree():
    r1 = energy_from_fringes(TB, Lc=60e-3, b=1e-3, kind="Ec")
    r2 = energy_from_fringes(TB, L=r1.L)
    assert r1.kind == "Ec"
    assert r1.energy == pytest.approx(r2.energy, rel=1e-14)
    assert r2.a == pytest.approx(r1.a, rel=1e-9)
    r3 = energy_from_fringes(TB, L=0.0625, wc=0.01, w=0.02)
    assert r3.energy_apparent == pytest.approx(r3.energy / 2)
    assert r3.as_dict()["Lc_m"] is None


def test_energy_series_and_plot():
    t = np.logspace(1, 4, 7)
    L = np.linspace(0.075, 0.063, 7)
    df = energy_series(t, L, TB)
    assert list(df.columns) == ["t_s", "L_m", "energy_J_m2", "kind"]
    assert np.all(np.diff(df["energy_J_m2"]) > 0)
    ax = plot_energy_series(df, label="run 1")
    assert ax.get_xscale() == "log"
    assert len(ax.lines) == 1
    import matplotlib.pyplot as plt

    plt.close(ax.figure)


# ---- bad inputs -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("call", "field"),
    [
        (lambda: adhesion_energy(0.0, TB), "L"),
        (lambda: adhesion_energy(-0.01, TB), "L"),
        (lambda: adhesion_energy(1e-4, TB), "tb"),
        (lambda: adhesion_energy(0.06, TB, material="unobtainium"), "material"),
        (lambda: adhesion_energy(0.06, TB, rigid=True, correction=True), "correction"),
        (lambda: fringe_offset(0.06, TB, 0.0), "wavelength"),
        (lambda: fringe_offset(0.06, TB, -1e-6), "wavelength"),
        (lambda: fringe_offset(0.06, 1e-7, 1.1e-6), "wavelength"),
        (lambda: fringe_offset(0.06, TB, LAM, order=-1), "order"),
        (lambda: unbonded_length(1e-4, TB, b=0.0), "tb"),
        (lambda: energy_from_fringes(TB), "L"),
        (lambda: energy_from_fringes(TB, L=0.06, Lc=0.05), "L"),
        (lambda: energy_from_fringes(TB, L=0.06, kind="E"), "kind"),
        (lambda: energy_series([1.0, 1.0], [0.06, 0.06], TB), "t"),
        (lambda: Material("bad", E=-1.0, nu=0.3), "E"),
        (lambda: Material("bad", E=1e9, nu=0.7), "nu"),
    ],
)
def test_bad_inputs_raise_input_error(call, field):
    with pytest.raises(InputError) as info:
        call()
    assert info.value.field == field
    assert "\n" not in str(info.value)


def test_correction_cancels_when_a_comes_from_the_profile():
    # L + χ tw = Lc + b + s(L + χ tw): the same equation as without the correction
    for material in ("thesis", "si100-110"):
        plain = energy_from_fringes(TB, Lc=60e-3, material=material)
        corr = energy_from_fringes(TB, Lc=60e-3, material=material, correction=True)
        chi_h = crack_length_correction(material) * TW
        assert corr.L + chi_h == pytest.approx(plain.L, rel=1e-12)
        assert corr.energy == pytest.approx(plain.energy, rel=1e-12)
        # with a given independently the correction does change the energy (≈ −2.9 %)
        fixed = energy_from_fringes(TB, Lc=60e-3, a=1.5e-3, material=material,
                                    correction=True)
        ref = energy_from_fringes(TB, Lc=60e-3, a=1.5e-3, material=material)
        assert fixed.energy / ref.energy - 1 == pytest.approx(-4 * chi_h / 62.5e-3, rel=0.05)
