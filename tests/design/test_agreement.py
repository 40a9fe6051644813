"""The agreement matrix: the static screen and the simulation give the same verdict.

Each case is screened (:mod:`bondlab.design.screen`) and simulated
(:mod:`bondlab.design.dynamic`) with the 1D model at a coarse resolution (1.5 cells per
adhesive zone instead of 3, the step tolerance × 8): the reduced resolution that keeps
the matrix within the CI budget (marked ``slow``, which CI still runs). The 1D model is
valid for the verdict on every case here: the energy balance Eac against El is per unit
area (the width sets the speed, not whether the front goes on), full-width trenches are
1D, and the triangle's and the tournament's cavities enter as Eac = Ea·wc(x)/w (Ch. V,
within 10 %) — the 2D model would resolve the front's shape across the beam, not a
different balance.

Columns: the case, the scene, the substrate (bow b, or waviness "a,n"), and the screen
verdict the matrix expects (``None``: bonds fully; a number: the screen's stop x in mm, to
1 mm — a regression pin: the closed forms behind it are tested in test_screen.py).
The test asserts that the screen gives it, that the simulation gives the same verdict,
and, where both stop, that the stops are within :data:`STOP_TOL_M` (the simulated front
creeps towards the static equilibrium and the stop test — moved less than 1 % of the law
speed over 0.5 s — ends it a little short). Every case of the matrix is robust (the
screen's verdict is the same over Eac ± 10 %), so none is a near-margin one.

Two 2D cases (:data:`MATRIX_2D`) need the 2D model: a 3 cm × 4 mm beam with a stripe
cavity along its centre line from mid-length (wc = 2 mm, Eac = Ea/2), on a small bow.
Its width is 1.04 d (the 2D law's length, eq. IV.9), where the fidelity table leaves the
1D model out (w/d ≥ 20), so ``auto`` runs 2D time stepping and so does the test (1.5
cells, about 7 s CPU each).

Two disagreements were found while building the matrix. They are not near the margin;
they are kept out of it and each is tested with its cause below, so that the record
keeps reporting them: a straight plate started over a concave-up substrate never starts
(the start model), and a front that stops at a trench's far edge although the plate is
back in adhesion range (a restart barrier the static screen does not model).
"""

from __future__ import annotations

import dataclasses
import math

import pytest

from bondlab.design.command import design_scene, load_target, with_substrate
from bondlab.design.dynamic import choose_dynamic, sensible_t_end
from bondlab.design.path import BeamPath
from bondlab.design.substrate import substrate_of
from bondlab.params import Cavity, Gravity, Scene

#: Coarse resolution of the dynamic runs (cells across the adhesive zone).
CELLS = 1.5
#: Largest distance between the screen's and the simulation's stop, m.
STOP_TOL_M = 5e-3


def _trench(x1: float, width: float) -> Scene:
    """The thesis beam with one full-width trench, 0.75 µm deep."""
    return dataclasses.replace(Scene(), name=f"trench_{width * 1e3:g}mm",
                               cavities=(Cavity(kind="rect", x0=x1, x1=x1 + width,
                                                depth=0.75e-6),))


def _weightless(name: str) -> Scene:
    return dataclasses.replace(load_target(name), gravity=Gravity(g=0.0))


def _conformed(scene) -> Scene:
    """The scene started with the plate on the substrate (the thesis's II.3.3 start)."""
    scene = load_target(scene) if isinstance(scene, str) else scene
    return dataclasses.replace(scene, initial=dataclasses.replace(scene.initial,
                                                                  plate="conformed"))


#: (case, scene, bow m or None, waviness "a,n" or None, expected screen stop in mm or None)
MATRIX = [
    # triangle (thesis III.4.2: wc from 20 mm to 2 mm) on a bow: it stops where Eac falls
    # under El at the front; the base's Eac = 4 mJ/m² tolerates about 197 µm
    ("triangle, b = 150 um", "triangle", 150e-6, None, None),
    ("triangle, b = 400 um", "triangle", 400e-6, None, 128.9),
    ("triangle, b = 600 um", "triangle", 600e-6, None, 80.5),
    # trench beams: on a bow, a 3 mm trench leaves the plate out of adhesion range (the
    # static gap 204 nm > 3β), a 0.3 mm one does not (2 nm); S17B1's 4 cm beam with
    # 35 µm cannot start (El > Ea at the start edge)
    ("3 mm trench, b = 300 um", _trench(0.10, 3e-3), 300e-6, None, 100.0),
    ("0.3 mm trench, b = 300 um", _trench(0.10, 0.3e-3), 300e-6, None, None),
    ("S17B1 trenches, b = 35 um", "trench_S17B1_4cm", 35e-6, None, 0.0),
    # trench beams with waviness (eq. II.18), started on the substrate: the straight plate
    # would leave the start edge above the wave's first valley and never start
    # (test_straight_start_over_a_valley_never_starts)
    ("S17B1 trenches, a = 2 um", _conformed("trench_S17B1_4cm"), None, "2e-6,1", None),
    ("3 mm trench on a wave, a = 60 um", _conformed(_trench(0.14, 3e-3)), None,
     "60e-6,1", 140.0),
    # tournament B1 (stripes parallel to x, 25 % cavities: Eac = 0.75 Ea in its zones)
    ("tournament B1, b = 300 um", "tournament_B1", 300e-6, None, None),
    ("tournament B1, b = 700 um", "tournament_B1", 700e-6, None, 44.7),
    # a flat uniform beam with a large bow: the weight of the free plate carries the front
    # until El at the front exceeds Ea; without weight, or with more bow, it cannot start
    # (below the margin it bonds fully: test_dynamic.py confirms the margin on each side)
    ("flat beam, b = 800 um", "thesis_beam", 800e-6, None, 36.5),
    ("flat beam, b = 900 um: no start", "thesis_beam", 900e-6, None, 0.0),
    ("flat beam weightless, b = 630 um", _weightless("thesis_beam"), 630e-6, None, 0.0),
]


def _stripe_2d() -> Scene:
    """3 cm × 4 mm beam, a 2 mm-wide stripe cavity on its centre line from x = 15 mm."""
    plate = dataclasses.replace(Scene().plate, length=0.03, width=4e-3)
    cav = Cavity(kind="rect", x0=0.015, x1=0.03, y0=1e-3, y1=3e-3, depth=10e-6)
    return dataclasses.replace(Scene(), name="stripe_2d", plate=plate, cavities=(cav,))


#: The 2D cases (same columns). El = D (2b/R²)²/2 (IV.16): 7.9 mJ/m² at 6 µm, under
#: Eac = 20 mJ/m² over the stripe; 25 mJ/m² at 11.3 µm (27.8 at the front, the weight's
#: relief shrinking towards the far edge), over it: the front stops where the stripe
#: starts (Ea = 40 mJ/m² before it)
MATRIX_2D = [
    ("2D stripe, b = 6 um", _stripe_2d(), 6e-6, None, None),
    ("2D stripe, b = 11.3 um", _stripe_2d(), 11.3e-6, None, 15.0),
]
#: Largest distance between the stops on the 3 cm beam of the 2D cases, m.
STOP_TOL_2D_M = 1e-3


def _scene(entry) -> Scene:
    _, target, bow, waviness, _ = entry
    scene = load_target(target) if isinstance(target, str) else target
    return with_substrate(scene, bow, waviness, None)


@pytest.mark.slow  # ~30 s CPU in all at the reduced resolution: still run in CI
@pytest.mark.parametrize("entry", MATRIX, ids=[m[0] for m in MATRIX])
def test_screen_and_simulation_agree(entry):
    expected = entry[4]
    rec = design_scene(_scene(entry), dynamic="1d", cells_per_zone=CELLS)
    scr, dyn = rec["screen"], rec["dynamic"]
    if expected is None:
        assert scr["bonds_fully"] is True
    else:
        assert scr["stop_x_m"] == pytest.approx(expected * 1e-3, abs=1e-3)
    assert rec["verdict_robust"], "a matrix case must not be a near-margin one"
    assert rec["verdicts_agree"], rec["disagreement"]
    assert rec["disagreement"] is None and dyn["model"] == "1d"
    assert dyn["bonds_fully"] == scr["bonds_fully"]
    if expected is not None:
        assert dyn["stop_x_m"] == pytest.approx(scr["stop_x_m"], abs=STOP_TOL_M)
        assert rec["time_to_bond_s"] is None
    else:
        assert rec["time_to_bond_s"] > 0 and math.isfinite(rec["time_to_bond_s"])


@pytest.mark.slow  # ~7 s CPU each at 1.5 cells (2D time stepping): still run in CI
@pytest.mark.parametrize("entry", MATRIX_2D, ids=[m[0] for m in MATRIX_2D])
def test_screen_and_2d_simulation_agree(entry):
    """The fidelity table's own model for the narrow patterned beam is 2D; run it."""
    expected = entry[4]
    scene = _scene(entry)
    path = BeamPath(scene)
    t_end = sensible_t_end(scene, substrate_of(scene), path)
    name, why = choose_dynamic(scene, path=path, t_end=t_end)
    assert name == "2d" and "1d (cavities = pattern, w/d = 1.04" in why
    rec = design_scene(scene, dynamic="2d", cells_per_zone=CELLS)
    scr, dyn = rec["screen"], rec["dynamic"]
    if expected is None:
        assert scr["bonds_fully"] is True
    else:
        assert scr["stop_x_m"] == pytest.approx(expected * 1e-3, abs=1e-4)
    assert rec["verdict_robust"] and dyn["model"] == "2d"
    assert rec["verdicts_agree"], rec["disagreement"]
    assert dyn["bonds_fully"] == scr["bonds_fully"]
    if expected is not None:
        assert dyn["stop_x_m"] == pytest.approx(scr["stop_x_m"], abs=STOP_TOL_2D_M)
    else:
        assert rec["time_to_bond_s"] > 0 and math.isfinite(rec["time_to_bond_s"])


def test_matrix_has_every_family():
    """The issue's matrix: ≥ 12 cases over the four families, bonding and stopping, and
    a 2D case of each verdict."""
    assert len(MATRIX) >= 12
    names = " ".join(m[0] for m in MATRIX)
    for family in ("triangle", "trench", "tournament", "flat beam"):
        assert family in names
    assert sum(m[4] is None for m in MATRIX) >= 4 and sum(m[4] is not None
                                                          for m in MATRIX) >= 4
    assert {m[4] is None for m in MATRIX_2D} == {True, False}


# -- the disagreements found, kept out of the matrix and documented -------------------------
def test_straight_start_over_a_valley_never_starts():
    """Cause: the start model. The simulator's default start is the straight plate that
    clears the substrate from the start edge; over a concave-up start (the S17B3 spacer's
    clamp side, a wave's first valley) it leaves the start edge at an angle to the
    substrate (here 1.125 b/Rb), out of adhesion range within the adhesive zone, and the
    front never starts, while the screen assumes a front pressed on at the start (and
    finds b = H/3 = 67 µm bonds fully). The record says so and names the cause."""
    scene = with_substrate(load_target("S17B3_H200"), 67e-6, None, None)
    rec = design_scene(scene, dynamic="1d", cells_per_zone=CELLS)
    assert rec["screen"]["bonds_fully"] is True and rec["verdict_robust"]
    assert rec["dynamic"]["bonds_fully"] is False
    assert rec["dynamic"]["stop_x_m"] < 1e-3
    assert rec["verdicts_agree"] is False and "never left its start" in rec["disagreement"]
    started = design_scene(_conformed(scene), dynamic="1d", cells_per_zone=CELLS,
                           t_end=5.0)  # on the substrate it starts (no verdict in 5 s)
    assert started["dynamic"]["x_final_m"] > 0.02


def test_restart_barrier_after_a_trench_is_reported():
    """Cause: a restart barrier the screen does not model. S17B1's 4 cm beam with a 20 µm
    bow: the static check finds the plate back in adhesion range at the first trench's far
    edge (gap 0.5 nm < 3β) and El at the front under Ea everywhere, so the screen bonds
    fully; the simulated front crosses the 100 µm trench, re-bonds at its far edge and
    stays there (the adhesive zone, 0.29 mm, wider than the trench, has to re-form under
    a drive cut by the bow). The thesis's S17B1 also stopped after a few trenches. Not a
    near-margin case: the record reports both verdicts and the disagreement."""
    scene = with_substrate(load_target("trench_S17B1_4cm"), 20e-6, None, None)
    rec = design_scene(scene, dynamic="1d", cells_per_zone=CELLS)
    assert rec["screen"]["bonds_fully"] is True and rec["verdict_robust"]
    assert rec["features"][0]["rebonds"] and rec["features"][0]["gap_m"] < 1e-9
    assert rec["dynamic"]["stop_x_m"] == pytest.approx(5.05e-3, abs=1e-4)
    assert rec["bonds_fully"] is False and rec["screen"]["bonds_fully"] is True
    assert rec["verdicts_agree"] is False and "investigate" in rec["disagreement"]
    assert rec["features"][0]["crossing_time_s"] > 0  # it did cross the first trench
