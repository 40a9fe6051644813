"""Static blade equilibrium (chapter V.1) against eq. II.12 and a J-integral closed form."""

import numpy as np
import pytest
from scipy.optimize import brentq

from bondlab.errors import InputError
from bondlab.laws import static_unbonded_length
from bondlab.params import load_scene
from bondlab.sim.run import blade_equilibrium_1d

BLADE = load_scene("thesis_blade")


@pytest.mark.parametrize("tb", [100e-6, 300e-6, 500e-6])
def test_unbonded_length_matches_II12_without_gravity(tb):
    scene = BLADE.with_overrides([f"blade.thickness={tb}"])
    r = blade_equilibrium_1d(scene, gravity=False)
    law = float(static_unbonded_length(tb, scene.plate.D, 0.04))
    assert r.unbonded_length_m == pytest.approx(law, rel=0.01)
    assert r.unbonded_length_m == pytest.approx(law, rel=1e-3)  # in fact to 0.1 %
    assert r.error_estimate_rel < 1e-3
    # the 15 nm threshold front sits ~0.5 mm closer to the blade than the clamp point
    assert 0.3e-3 < r.unbonded_length_m - r.to_dict()["L_front_m"] < 0.7e-3


def test_gravity_shortens_the_unbonded_length():
    # The plate's weight (G = -16.6 Pa) bends it down: L is 0.5 % (100 um) to 2.5 %
    # (500 um) shorter than II.12, which has no gravity.
    rel = []
    for tb in (100e-6, 500e-6):
        r = blade_equilibrium_1d(BLADE.with_overrides([f"blade.thickness={tb}"]),
                                 error_estimate=False)
        rel.append(r.to_dict()["L_vs_law_rel"])
    assert -0.01 < rel[0] < -0.002 and -0.035 < rel[1] < -0.015


@pytest.mark.parametrize("b", [200e-6, 400e-6])
def test_bowed_substrate_against_j_integral(b):
    # Independent closed form: the free span is the cubic clamped at the contact point on
    # the substrate's tangent and pinned on the blade; equilibrium when
    # (D/2) (kappa_tip - kappa_substrate)^2 = Ea, i.e. 3 tb / l^2 - b / R^2 = sqrt(2 Ea / D).
    scene = BLADE.with_overrides(["blade.thickness=150e-6", "substrate.shape=\"bow\"",
                                  f"substrate.bow={b}", "gravity.g=0"])
    D, R, tb = scene.plate.D, scene.plate.R, 150e-6
    ell = brentq(lambda L: 3 * tb / L**2 - b / R**2 - np.sqrt(2 * 0.04 / D), 0.01, 0.19)
    r = blade_equilibrium_1d(scene, error_estimate=False)
    # compare the threshold front, shifted by the 0.49 mm threshold offset of the flat case
    flat = blade_equilibrium_1d(BLADE.with_overrides(["blade.thickness=150e-6"]),
                                error_estimate=False, gravity=False)
    offset = flat.unbonded_length_m - flat.to_dict()["L_front_m"]
    assert r.to_dict()["L_front_m"] + offset == pytest.approx(ell, rel=0.005)


def test_blade_too_thick_for_the_plate_is_refused():
    with pytest.raises(InputError, match="blade.thickness"):
        blade_equilibrium_1d(BLADE.with_overrides(["blade.thickness=5e-3"]))
