"""The travelling wave of two free plates (bondlab.sim.pair_wave): the gap of a free pair
is one plate of rigidity D D_b/(D + D_b) under the net weight D_eff (q/D − q_b/D_b)."""

import pytest

from bondlab.compare.fidelity import choose_model
from bondlab.errors import InputError
from bondlab.params import load_scene
from bondlab.sim.driver import Resolution, run_wave
from bondlab.sim.models import predict
from bondlab.sim.pair_wave import equivalent_plate

BASE = load_scene("thesis_beam_1d")
FREE = ["substrate.deformable=true", "substrate.support=free"]


def test_the_equivalent_plate_of_identical_and_of_a_thicker_bottom_wafer():
    """t_b = tw: D_eff = D/2 and no net weight; t_b = 2 tw: D_b = 8 D, D_eff = 8 D/9 and
    q_eff = (8/9)(1 − 2/8) q = 2 q/3."""
    same = equivalent_plate(BASE.with_overrides(FREE))
    assert same.plate.D == pytest.approx(BASE.plate.D / 2, rel=1e-12)
    assert same.gravity.g == pytest.approx(0.0, abs=1e-12)
    assert not same.substrate.deformable
    thick = equivalent_plate(BASE.with_overrides([*FREE, "substrate.thickness=1450e-6"]))
    assert thick.plate.D == pytest.approx(BASE.plate.D * 8 / 9, rel=1e-12)
    assert thick.gravity.g == pytest.approx(BASE.gravity.g * 2 / 3, rel=1e-12)
    assert thick.plate.thickness == BASE.plate.thickness


@pytest.mark.parametrize("t_b", [725e-6, 1450e-6])
def test_a_free_pair_under_its_weight_runs_as_its_equivalent_plate(t_b):
    """Time stepping of both plates (BondingPair1D, gravity on) against one plate with
    D_eff and q_eff on a rigid bottom: the fronts agree to 5e-4 after 0.6 s (measured
    4.4e-4 and 2.2e-4 at 1.5 cells)."""
    pair = BASE.with_overrides([*FREE, f"substrate.thickness={t_b}"])
    res = Resolution.for_scene(pair, 1.5)
    x_pair = run_wave(pair, res, t_end=0.6).front["x_front_m"].iloc[-1]
    x_one = run_wave(equivalent_plate(pair), res, t_end=0.6).front["x_front_m"].iloc[-1]
    assert x_pair > 0.01
    assert x_pair == pytest.approx(x_one, rel=1e-3)


def test_the_wave_of_a_free_pair_is_faster_than_one_plate_and_the_table_picks_it():
    """Two identical wafers share the bending: v ∝ D^(-1/4) without weight, 2^(1/4) × a
    plate on a rigid bottom (both weightless), and the fidelity table sends the steady
    question to the wave (1 s) rather than two-plate time stepping (minutes)."""
    pair = BASE.with_overrides([*FREE, "gravity.g=0"])
    one = BASE.with_overrides(["gravity.g=0"])
    v_pair = predict(pair, "wave").velocity_m_s
    v_one = predict(one, "wave").velocity_m_s
    assert v_pair / v_one == pytest.approx(2 ** 0.25, rel=5e-3)
    choice = choose_model(pair)
    assert choice.model == "wave" and choice.features["substrate"] == "free pair"
    clamped = BASE.with_overrides(["substrate.deformable=true", "substrate.support=clamped"])
    assert choose_model(clamped).model == "1d"


@pytest.mark.parametrize("overrides, field", [
    (["substrate.deformable=true", "substrate.support=clamped"], "substrate.support"),
    ([*FREE, "substrate.shape=bow", "substrate.bow=1e-4"], "substrate.support"),
    ([*FREE, "substrate.thickness=500e-6"], "substrate.thickness"),
])
def test_two_plates_without_a_steady_wave_are_refused(overrides, field):
    with pytest.raises(InputError) as exc:
        predict(BASE.with_overrides(overrides), "wave")
    assert exc.value.field == field
