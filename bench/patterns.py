"""The 15 tournament zones the thesis simulated, with the 2D law by the weighting rule.

    python bench/patterns.py

One row per bundled scene ``tournament_<sample>_z<zone>`` (docs/physics.md §6): the zone's
layout (model/masks/tournament_B*.toml, stripes at pitch w/n), the thesis's weighting-rule
inputs of the 2D law (docs/physics.md §4: the widest bonded strip wi and Eac = Ea · wc / w,
:func:`bondlab.masks.weighting_rule`) and the 2D law velocity (eq. IV.6) at (Eac, wi),
beside the flat beam's 2D law at (Ea, w) for scale. Closed forms only: no simulation runs.
"""

from __future__ import annotations

import platform

from bondlab.laws import velocity_2d
from bondlab.masks import (
    TOURNAMENT_SAMPLES,
    load_mask,
    tournament_scene_name,
    weighting_rule,
    zone_law_velocity,
)
from bondlab.params import load_scene


def rows() -> list[dict]:
    """One dict per tournament run: geometry, weighting-rule inputs, law velocities (SI)."""
    out = []
    for sample, mask_name, depth in TOURNAMENT_SAMPLES:
        mask = load_mask(mask_name)
        for zone in mask.zones:
            name = tournament_scene_name(sample, zone.zone)
            scene = load_scene(name)
            a, p = scene.adhesion, scene.plate
            rule = weighting_rule(zone, a.Ea)
            out.append({
                "scene": name, "sample": sample, "beam": mask_name.split("_")[-1],
                "zone": zone.zone, "depth_m": depth, "count": zone.count,
                "cavity_width_m": zone.cavity_width, "pitch_m": zone.pitch,
                "cavity_ratio": zone.cavity_ratio, "wi_m": rule.wi_m, "wc_m": rule.wc_m,
                "Ea_J_m2": a.Ea, "Eac_J_m2": rule.Eac_J_m2,
                "v_law_m_s": zone_law_velocity(zone, scene),
                "v_flat_m_s": float(velocity_2d(a.Ea, a.z0, scene.fluid.eta, p.D, p.width)),
            })
    return out


def main() -> None:
    print(f"# bench/patterns.py — {platform.machine()}, Python {platform.python_version()}, "
          "closed forms only")
    print("| scene | depth (µm) | cavities | pitch (mm) | ratio | wi (mm) | wc (mm) | "
          "Eac (mJ/m²) | 2D law at (Eac, wi) (mm/s) | flat beam (Ea, w) (mm/s) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows():
        print(f"| {r['scene']} | {r['depth_m'] * 1e6:g} | {r['count']:g} × "
              f"{r['cavity_width_m'] * 1e3:g} mm | {r['pitch_m'] * 1e3:.4g} | "
              f"{r['cavity_ratio'] * 100:.0f} % | {r['wi_m'] * 1e3:.4g} | "
              f"{r['wc_m'] * 1e3:.4g} | {r['Eac_J_m2'] * 1e3:.2f} | "
              f"{r['v_law_m_s'] * 1e3:.2f} | {r['v_flat_m_s'] * 1e3:.2f} |")


if __name__ == "__main__":
    main()
