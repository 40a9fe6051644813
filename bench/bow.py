"""The bow study: front velocity against bow, and where the energy goes (docs/physics.md §3).

For b = 0, 100, 200, 400 µm (bow II.17 on a fixed bottom wafer), straight and conformed
starts (``[initial] plate``), gravity on and off, 1D (and 2D at 1.5 cells per zone with
``--2d``), each run carries two energy audits (:mod:`bondlab.sim.energy`): the whole run
(its ``residual_rel`` = |residual| / A and ``residual_rel_largest`` = |residual| / the
largest term, the measure where A is not the largest, as on a stopped front) and its
steady part, from ``--t-steady`` to the end, turned into energies per bonded area (J/m²)
by the front's advance over that span:

* ``A`` the adhesion work (≈ Ea), ``dB`` the bending energy stored (≈ El = 2 D b²/R⁴,
  eq. IV.16, for a plate bent onto the dome), ``dG`` the gravitational potential (< 0:
  the plate's weight coming down pays), ``V`` the viscous dissipation: what drives the air
  out, V = A − dB − dG.
* ``law`` is the Ea − El law (IV.16): v/v_flat = ((Ea − El)/Ea)^(5/4) (v ∝ Ea^(5/4), IV.1).
* ``drive`` is (V/V_flat)^(5/4), what the same law says from the audited drive; ``channel``
  = (v/v_flat) / drive is what the drive does not explain: > 1 where the air channel
  ahead of the front is wider over the dome (less dissipation per unit velocity).

The spacer experiment (Tab. IV.4) is listed beside it: H = 0, 350, 450, 600 µm, b ≈ H/3
(plastic support) and b = H, Rb = 9 cm, Ea = 56 mJ/m², measured 32–43 mm/s throughout.

The two-plate rows: ``--pair2d`` (2D, a bowed bottom wafer as thick as the top one,
clamped at both ends, b from ``--bows``) and ``--spacer`` (1D, Tab. IV.4's bench: a flat
bottom wafer clamped at both ends over a rigid spacer of height H at 85 mm, Ea =
56 mJ/m², H from ``--heights``).

``--chuck`` (a bottom wafer as thick as the top one, bowed by nature, lying on a chuck;
straight start, g = 9.81) and ``--spacer`` (``--ea`` its adhesion energy) run 1D, or 2D
with ``--2d``.

    python bench/bow.py [--2d | --deformable | --chuck [--2d] | --pair2d | --spacer [--2d]]
        [--cells 3]
        [--bows 0,400] [--heights 0,350] [--ea 0.056] [--t-end 5] [--markdown]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import pandas as pd

from bondlab.laws import bow_elastic_energy, spacer_elastic_energy
from bondlab.params import Scene, load_scene
from bondlab.sim.driver import Resolution, fit_front, run_wave
from bondlab.sim.energy import EnergyTracker
from bondlab.sim.pair2d import BondingPair2D
from bondlab.sim.problem2d import BondingProblem2D
from bondlab.sim.run2d import cross_nodes

BOWS_M = (0.0, 100e-6, 200e-6, 400e-6)
#: Tab. IV.4: spacer heights, m; adhesion energy of that experiment, J/m²; spacer length.
SPACER_H_M = (0.0, 350e-6, 450e-6, 600e-6)
SPACER_EA = 0.056
SPACER_RB_M = 0.09


def run_row(scene: Scene, model: str, cells: float, t_steady: float) -> dict:
    """One run: velocity and the two audits (whole run, steady part per bonded area)."""
    res = Resolution.for_scene(scene, cells)
    whole, steady = EnergyTracker(), EnergyTracker(t_from=t_steady)
    make = None
    width = 1.0
    if model == "2d":
        y, sym = cross_nodes(scene, res.h_fine)
        width = scene.plate.width
        kind = BondingPair2D if scene.substrate.deformable else BondingProblem2D

        def make(g):
            return kind(scene, g, y, sym)
    t0, c0 = time.perf_counter(), time.process_time()
    run = run_wave(scene, res, t_end=scene.run.t_end, make_problem=make,
                   extra_trackers=(whole, steady))
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    front = run.front  # the leading front (2D: a free edge leads by < 2 mm)
    v = (np.nan if run.reason == "stopped" else
         fit_front(front, "auto", scene.plate.length, run.reason).velocity_m_s * 1e3)
    t, x = front["t_s"].to_numpy(), front["x_front_m"].to_numpy()
    a = steady.audit
    dx = float(np.interp(a.t_end_s, t, x) - np.interp(a.t_start_s, t, x))
    area = dx * width if dx > 0 else np.nan
    return {"v_mm_s": v, "x_end_mm": x[-1] * 1e3, "A": a.adhesion_work / area,
            "dB": a.bending_energy / area, "dG": a.gravitational_potential / area,
            "V": a.viscous_dissipation / area, "residual_rel": whole.audit.residual_rel,
            "residual_rel_largest": whole.audit.residual_rel_largest,
            "steady_residual_rel": a.residual_rel, "status": run.reason or "steady",
            "wall_s": wall, "cpu_s": cpu}


def study(models=("1d",), cells=3.0, cells_2d=1.5, t_end=5.0, t_steady=1.0,
          bows=BOWS_M, starts=("straight", "conformed"), gravities=(9.81, 0.0)
          ) -> pd.DataFrame:
    """The v(b) table: one row per model, gravity, start and bow.

    ``models``: ``1d``, ``2d`` (fixed bottom wafer), ``1d-deformable`` and
    ``2d-deformable`` (the two-plate model: a bottom wafer as thick as the top one, bowed
    by nature and clamped at both ends in its natural shape), ``1d-chuck`` and
    ``2d-chuck`` (the same bottom wafer lying on a chuck, ``substrate.support =
    "chuck"``).
    """
    rows = []
    for model in models:
        two_d = model.startswith("2d")
        base = load_scene("thesis_beam" if two_d else "thesis_beam_1d",
                          [f"run.t_end={t_end}"])
        if model.endswith("deformable") or model.endswith("chuck"):
            support = "chuck" if model.endswith("chuck") else "clamped"
            base = base.with_overrides(["substrate.deformable=true",
                                        f"substrate.support={support}"])
        for g in gravities:
            for start in starts:
                for b in bows:
                    s = base.with_overrides([f"gravity.g={g}", "substrate.shape=bow",
                                             f"substrate.bow={b}", f"initial.plate={start}"])
                    row = run_row(s, "2d" if two_d else "1d",
                                  cells_2d if two_d else cells, t_steady)
                    El = float(bow_elastic_energy(b, s.plate.R, s.plate.D))
                    Ea = s.adhesion.Ea
                    law = ((Ea - El) / Ea) ** 1.25 if El < Ea else 0.0
                    rows.append({"model": model, "g": g, "start": start, "b_um": b * 1e6,
                                 "El": El, "law": law, **row})
    df = pd.DataFrame(rows)
    key = ["model", "g", "start"]
    flat = df[df.b_um == 0][[*key, "v_mm_s", "V"]]
    ref = df.merge(flat, on=key, how="left", suffixes=("", "_flat"))
    df["v_ratio"] = ref["v_mm_s"] / ref["v_mm_s_flat"]
    df["drive"] = np.clip(ref["V"] / ref["V_flat"], 0.0, None) ** 1.25
    df["channel"] = df["v_ratio"] / df["drive"]
    df["mechanism"] = [mechanism(r) for r in df.itertuples()]
    return df


def mechanism(r) -> str:
    """Which term of the audit makes the row faster or slower than its flat row."""
    if r.b_um == 0:
        return "reference"
    words = [f"bending costs {r.dB / r.A:+.0%} of A"]
    if r.g:
        words.append(f"weight pays {-r.dG / r.A:+.0%} of A")
    words.append(f"drive ×{r.drive:.2f}, channel ×{r.channel:.2f}")
    return "; ".join(words)


def spacer_runs(cells=1.5, t_end=5.0, t_steady=1.0, heights=SPACER_H_M,
                x_spacer=0.085, start="conformed", model="1d", Ea=SPACER_EA
                ) -> pd.DataFrame:
    """Tab. IV.4 simulated: the two-plate model (``model`` 1d, or 2d on the 2 cm thesis
    beam), a flat bottom wafer as thick as the top one, clamped at both ends and lifted
    by a rigid spacer of height H at 85 mm (Fig. IV.31), Ea = 56 mJ/m² (``Ea``), gravity
    on; audit per bonded area as in :func:`study` (the bending term is both wafers').
    The start is ``conformed``: a straight plate over a bottom wafer clamped flat at the
    start edge opens linearly there, out of the well's reach, and the front never leaves
    the start edge (measured at H = 150 and 200 µm: stopped at 7 and 5 µm)."""
    beam = "thesis_beam" if model == "2d" else "thesis_beam_1d"
    base = load_scene(beam, [f"run.t_end={t_end}", f"adhesion.Ea={Ea}",
                                         f"initial.plate={start}",
                                         "substrate.deformable=true",
                                         "substrate.support=spacer",
                                         f"substrate.spacer_x={x_spacer}"])
    rows = []
    for H in heights:
        s = base.with_overrides([f"substrate.spacer_height={H}"])
        row = run_row(s, model, cells, t_steady)
        rows.append({"model": f"{model} two plates, spacer", "g": 9.81, "start": start,
                     "H_um": H * 1e6, **row})
    df = pd.DataFrame(rows)
    flat = (df[df.H_um == 0].iloc[0] if (df.H_um == 0).any()
            else pd.Series(np.nan, index=df.columns))
    df["v_ratio"] = df["v_mm_s"] / flat["v_mm_s"]
    df["drive"] = np.clip(df["V"] / flat["V"], 0.0, None) ** 1.25
    df["channel"] = df["v_ratio"] / df["drive"]
    df["b_um"] = df["H_um"]
    df["mechanism"] = [mechanism(r) for r in df.itertuples()]
    return df


def spacer_table(D: float) -> pd.DataFrame:
    """Tab. IV.4 beside the study: El (IV.15 at the clamp, IV.16 as a bow) and the law."""
    rows = []
    for H in SPACER_H_M:
        for label, b in (("H/3", H / 3.0), ("H", H)):
            El_max = float(spacer_elastic_energy(0.0, b, SPACER_RB_M, D))
            El_bow = float(bow_elastic_energy(b, SPACER_RB_M, D))
            law = ((SPACER_EA - El_bow) / SPACER_EA) ** 1.25 if El_bow < SPACER_EA else 0.0
            rows.append({"H_um": H * 1e6, "b": label, "b_um": b * 1e6,
                         "El_max_mJ_m2": El_max * 1e3, "El_bow_mJ_m2": El_bow * 1e3,
                         "law_ratio": law, "measured_mm_s": "32–43"})
    return pd.DataFrame(rows)


def markdown(df: pd.DataFrame) -> str:
    """A pipe table (4 significant digits)."""
    def cell(v):
        return f"{v:.4g}" if isinstance(v, float) else str(v)
    lines = ["| " + " | ".join(df.columns) + " |", "|" + "---|" * len(df.columns)]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |"
              for row in df.itertuples(index=False)]
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--2d", dest="two_d", action="store_true", help="also 2D, 1.5 cells")
    ap.add_argument("--deformable", action="store_true",
                    help="only the two-plate rows (1D, b = 0 and 400 µm, straight start)")
    ap.add_argument("--chuck", action="store_true",
                    help="only the rows of a bottom wafer lying on a chuck (1D, or 2D with "
                         "--2d; straight, g = 9.81)")
    ap.add_argument("--pair2d", action="store_true",
                    help="only the 2D two-plate rows (b = 0..400 µm, straight, g = 9.81)")
    ap.add_argument("--spacer", action="store_true",
                    help="only the spacer rows (1D two plates, Ea = 56 mJ/m², Tab. IV.4)")
    ap.add_argument("--bows", default=None, help="comma-separated b in µm (default all)")
    ap.add_argument("--heights", default=None,
                    help="comma-separated spacer heights H in µm (default 0,350,450,600)")
    ap.add_argument("--t-end", type=float, default=5.0)
    ap.add_argument("--start", default="conformed", help="the spacer rows' initial.plate")
    ap.add_argument("--ea", type=float, default=SPACER_EA,
                    help="the spacer rows' adhesion energy, J/m² (default 0.056)")
    ap.add_argument("--cells", type=float, default=3.0)
    ap.add_argument("--markdown", action="store_true")
    args = ap.parse_args()
    bows = BOWS_M if args.bows is None else tuple(float(b) * 1e-6
                                                  for b in args.bows.split(","))
    if args.spacer:
        heights = SPACER_H_M if args.heights is None else tuple(
            float(h) * 1e-6 for h in args.heights.split(","))
        df = spacer_runs(cells=args.cells, t_end=args.t_end, heights=heights,
                         start=args.start, model="2d" if args.two_d else "1d",
                         Ea=args.ea)
        cols = ["model", "H_um", "status", "x_end_mm", "v_mm_s", "v_ratio", "A", "dB", "dG",
                "V", "drive", "channel", "residual_rel", "residual_rel_largest", "wall_s",
                "cpu_s"]
        print(markdown(df[cols]) if args.markdown else df[cols].round(4).to_string())
        print(markdown(df[["H_um", "mechanism"]]) if args.markdown else
              df[["H_um", "mechanism"]].to_string())
        return
    if args.pair2d:
        df = study(("2d-deformable",), cells_2d=args.cells, bows=bows, starts=("straight",),
                   gravities=(9.81,), t_end=args.t_end)
    elif args.chuck:
        df = study(("2d-chuck" if args.two_d else "1d-chuck",), cells=args.cells,
                   cells_2d=args.cells, bows=bows, starts=("straight",), gravities=(9.81,),
                   t_end=args.t_end)
    elif args.deformable:
        df = study(("1d-deformable",), cells=args.cells, bows=(0.0, 400e-6),
                   starts=("straight",))
    else:
        df = study(("1d", "2d") if args.two_d else ("1d",), cells=args.cells)
    cols = ["model", "g", "start", "b_um", "v_mm_s", "v_ratio", "law", "A", "dB", "dG", "V",
            "drive", "channel", "residual_rel", "residual_rel_largest", "wall_s", "cpu_s"]
    sp = spacer_table(load_scene("thesis_beam").plate.D)
    if args.markdown:
        print(markdown(df[cols]))
        print()
        print(markdown(df[["model", "g", "start", "b_um", "mechanism"]]))
        print()
        print(markdown(sp))
    else:
        with pd.option_context("display.width", 200, "display.max_columns", 30):
            print(df[cols].round(4).to_string(index=False))
            print(df[["model", "g", "start", "b_um", "mechanism"]].to_string(index=False))
            print(sp.round(3).to_string(index=False))


if __name__ == "__main__":
    main()
