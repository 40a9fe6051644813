"""Closed-form laws against the thesis's numbers (docs/physics.md §2, §4), each to 0.5 %."""

import numpy as np
import pytest

from bondlab import laws
from bondlab.params import Scene

BASE = Scene()
D = BASE.plate.D
Ea, z0, eta = 0.04, 50e-9, 1.85e-5
REL = 5e-3


def test_plate_rigidity_matches_table_II2():
    assert BASE.plate.Ee == pytest.approx(1.7469e11, rel=1e-4)
    assert D == pytest.approx(5.5476, rel=1e-4)
    assert BASE.G == pytest.approx(-16.572, rel=1e-4)


def test_rieutord_1d_law():
    assert laws.velocity_1d(Ea, z0, eta, D) == pytest.approx(8.09e-3, rel=REL)
    assert laws.velocity_infinite(Ea, z0, eta, D) == pytest.approx(11.4e-3, rel=REL)


def test_2d_law_at_2cm():
    assert laws.velocity_2d(Ea, z0, eta, D, 0.02) == pytest.approx(13.85e-3, rel=REL)


def test_reduction_distance_and_dimensionless_law():
    d = laws.reduction_distance(Ea, z0, D)
    assert d == pytest.approx(3.84e-3, rel=REL)
    w = np.array([5e-3, 2e-2, 6e-2])
    v = laws.velocity_2d(Ea, z0, eta, D, w)
    v0 = laws.velocity_2d_v0(Ea, z0, eta, D)
    np.testing.assert_allclose(v / v0, laws.velocity_2d_dimensionless(w / d), rtol=1e-12)
    # d ≈ 3.4 L_static with tb -> z0 (docs/physics.md §4)
    assert d / laws.static_unbonded_length(z0, D, Ea) == pytest.approx(3.4, rel=0.02)


@pytest.mark.parametrize(("tb", "L"), [(100e-6, 49.98e-3), (300e-6, 86.57e-3), (500e-6, 111.76e-3)])
def test_static_unbonded_length_and_inverse(tb, L):
    got = laws.static_unbonded_length(tb, D, Ea)
    assert got == pytest.approx(L, rel=REL)
    assert laws.adhesion_from_static_length(got, tb, D) == pytest.approx(Ea, rel=1e-12)


@pytest.mark.parametrize(("b", "El"), [(200e-6, 4.44e-3), (400e-6, 17.75e-3)])
def test_bow_elastic_energy(b, El):
    assert laws.bow_elastic_energy(b, 0.1, D) == pytest.approx(El, rel=REL)


def test_spacer_energy_max_and_profile():
    assert laws.spacer_elastic_energy(0.0, 200e-6, 0.09, D) == pytest.approx(60.8e-3, rel=REL)
    # The profile reaches b at the spacer with zero slope; El is D/2 * u''^2 (IV.15 vs IV.14).
    Rb, b = 0.09, 200e-6
    assert laws.spacer_profile(Rb, b, Rb) == pytest.approx(b)
    x = np.linspace(0, Rb, 7)
    upp = b * (6.0 - 12.0 * x / Rb) / Rb**2
    np.testing.assert_allclose(laws.spacer_elastic_energy(x, b, Rb, D), 0.5 * D * upp**2,
                               rtol=1e-12, atol=1e-15)


def test_particle_defect_radius():
    Rd = laws.particle_defect_radius(725e-6, BASE.plate.Ee, Ea, 1e-6)
    assert 2 * Rd == pytest.approx(0.97e-2, rel=REL)


def test_apparent_energy_and_kelvin():
    assert laws.apparent_energy(0.04, 5e-3, 2e-2) == pytest.approx(0.01)
    # r_K at 50 % RH, 23 °C: 72e-3 / (33.36e27 * kT * ln 2) ≈ 0.76 nm
    r = laws.kelvin_radius(50.0)
    assert r == pytest.approx(72e-3 / (33.36e27 * 1.380649e-23 * 296.15 * np.log(2)), rel=1e-12)
    assert 0.7e-9 < r < 0.8e-9


def test_laws_are_vectorised_and_scale():
    E = np.array([0.02, 0.04, 0.08])
    v = laws.velocity_1d(E, z0, eta, D)
    slope = np.polyfit(np.log(E), np.log(v), 1)[0]
    assert slope == pytest.approx(1.25, abs=1e-12)


def test_scene_laws_bow_and_stopped_note():
    s = Scene().with_overrides(["substrate.shape=\"bow\"", "substrate.bow=400e-6"])
    out = laws.scene_laws(s)
    assert out["El_bow_J_m2"] == pytest.approx(17.75e-3, rel=REL)
    assert out["v2D_bow_m_s"] < out["v2D_m_s"]
    s = Scene().with_overrides(["substrate.shape=\"bow\"", "substrate.bow=800e-6"])
    out = laws.scene_laws(s)
    assert out["v2D_bow_m_s"] == 0.0 and "note" in out
