"""A synthetic campaign with known truth: the demo's and the tests' experiments.

:func:`render_campaign` writes a campaign folder (the layout of :mod:`bondlab.batch`):

* wave experiments: for every sample (beam width w, nominal — i.e. "measured" — Ea) and
  cycle, a sequence whose true velocity is the 2D law (IV.6) at ``Ea + offset`` (the
  thesis's systematic offset, +24 mJ/m²) times ``1 + noise_rel · N(0, 1)`` (cycle-to-cycle
  reproducibility, ±4 % at best in the thesis);
* blade experiments: stopped fronts whose L follows an adhesion energy growing with time
  (an S-curve in log t), for ``L(t) → Ea(t)``;
* one calibration disk (``calibration/disk.tif``) used by the wave experiments;
* optionally one deliberately corrupted experiment (a frame with a garbled header).

Everything is seeded; ``truth.json`` at the root records every true value.

Examples
--------
>>> import tempfile
>>> truth = render_campaign(tempfile.mkdtemp(), samples=[(0.02, 0.04)], cycles=1,
...                         blade_times_s=(), n_frames=8)
>>> sorted(truth["experiments"])
['W20-Ea40/cycle1']
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import tifffile

from bondlab.energy.dcb import adhesion_energy
from bondlab.laws import velocity_2d
from bondlab.params import Scene
from bondlab.synth.blade import render_stopped_front
from bondlab.synth.disk import render_disk
from bondlab.synth.scene import WaveSpec
from bondlab.synth.sequence import render_sequence

__all__ = ["DEFAULT_SAMPLES", "THESIS_OFFSET_J_M2", "energy_at_time", "render_campaign"]

#: The thesis's systematic Ea offset of the comparison (docs/physics.md §4), J/m².
THESIS_OFFSET_J_M2 = 0.024
#: (beam width m, nominal Ea J/m²): v vs w at 40 mJ/m² and v vs Ea at 2 cm.
DEFAULT_SAMPLES = ((0.01, 0.04), (0.02, 0.04), (0.04, 0.04), (0.02, 0.025), (0.02, 0.06))
_PX_PER_MM = 5.0
_DISK_MM = 8.0


def energy_at_time(t_s, E0=0.040, E1=0.080, t_half_s=1000.0, width_decades=0.6):
    """Ea(t): an S-curve in log t from E0 to E1 (docs/physics.md §2: ~40 → 80 mJ/m² over ~10 ks).

    Examples
    --------
    >>> round(float(energy_at_time(1000.0)) * 1e3, 1)
    60.0
    """
    x = (np.log10(np.asarray(t_s, dtype=float)) - math.log10(t_half_s)) / width_decades
    return E0 + (E1 - E0) / (1.0 + np.exp(-x))


def _length_for_energy(E, tb, tw):
    """Invert the symmetric-pair DCB energy E ∝ 1/L⁴ (I.3)."""
    L_ref = 0.06
    return L_ref * (adhesion_energy(L_ref, tb, tw, "thesis") / E) ** 0.25


def _write_toml(path: Path, lines: list[str]) -> None:
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def _render_wave(folder: Path, sample: str, cycle: int, w: float, Ea: float, v: float,
                 n_frames: int, rng: np.random.Generator) -> None:
    """One wave experiment: a sequence at true velocity ``v`` and its experiment.toml."""
    rows = round(w * 1e3 * _PX_PER_MM / 0.8)  # the beam (80 % of the rows) is w wide
    spec = WaveSpec(name="wave", shape=(rows, 240), n_frames=n_frames, fps=12.0,
                    velocity_m_s=v, x0_m=3e-3, px_per_mm_x=_PX_PER_MM, ramp_m=6e-3,
                    supersample=1, noise_rel=0.01, jitter_s=0.002,
                    drop_fraction=0.1, seed=int(rng.integers(1 << 31)))
    render_sequence(spec, folder)
    _write_toml(folder / "experiment.toml", [
        f'sample = "{sample}"', f"cycle = {cycle}", f"width_m = {w!r}", "",
        "[wafers]", 'material = "thesis"', "thickness_m = 725e-6", "",
        "[calibration]", 'disk = "../../calibration/disk.tif"',
        f"diameter_mm = {_DISK_MM!r}", "",
        "[scene]", 'base = "thesis_beam"', f'set = ["adhesion.Ea={Ea!r}"]',
    ])


def _render_blade(folder: Path, cycle: int, t_s: float, rng: np.random.Generator) -> dict:
    """One stopped front at time ``t_s`` (L from :func:`energy_at_time`); its truth."""
    tb, tw, b = 310e-6, 725e-6, 1e-3
    E = float(energy_at_time(t_s))
    L = float(_length_for_energy(E, tb, tw))
    sf = render_stopped_front(L, tb_m=tb, b_m=b, mm_per_px=0.05, rows=60, supersample=1,
                              rng=int(rng.integers(1 << 31)))
    folder.mkdir(parents=True, exist_ok=True)
    tifffile.imwrite(folder / "stopped.tif", sf.image)
    _write_toml(folder / "experiment.toml", [
        'sample = "BLADE-1"', f"cycle = {cycle}", 'image = "stopped.tif"',
        f"tb_m = {tb!r}", f"b_m = {b!r}", f"time_s = {float(t_s)!r}", "",
        "[wafers]", 'material = "thesis"', f"thickness_m = {tw!r}", "",
        "[calibration]", "mm_per_px = 0.05",
    ])
    return {"sample": "BLADE-1", "kind": "blade", "time_s": float(t_s), "L_m": L,
            "energy_J_m2": E}


def _render_corrupted(folder: Path) -> None:
    """A wave experiment whose first frame has a garbled header."""
    spec = WaveSpec(name="wave", shape=(48, 240), n_frames=6, px_per_mm_x=_PX_PER_MM,
                    supersample=1, seed=1)
    render_sequence(spec, folder)
    first = folder / "wave000001.tif"
    data = first.read_bytes()
    first.write_bytes(b"\0" * 64 + data[64:])
    _write_toml(folder / "experiment.toml", [
        'sample = "BROKEN"', "cycle = 1", "width_m = 0.02", "",
        "[calibration]", "mm_per_px = 0.2",
    ])


def render_campaign(root: str | Path, *, samples=DEFAULT_SAMPLES, cycles: int = 3,
                    offset_J_m2: float = THESIS_OFFSET_J_M2, noise_rel: float = 0.04,
                    blade_times_s=(60.0, 600.0, 6000.0), corrupted: bool = False,
                    n_frames: int = 16, seed: int = 2014) -> dict:
    """Render a campaign with known truth into ``root``.

    Parameters
    ----------
    root : str or Path
        Campaign folder (created).
    samples : sequence of (width_m, Ea_J_m2)
        One sample per pair; its nominal Ea is what the experiment.toml declares.
    cycles : int
        Bonding cycles per sample.
    offset_J_m2 : float
        True offset: the velocities follow the 2D law at ``Ea + offset``.
    noise_rel : float
        Cycle-to-cycle relative scatter of the true velocity.
    blade_times_s : sequence of float
        Times since bonding of the stopped-front pictures (empty: none).
    corrupted : bool
        Add an experiment whose first frame has a garbled header (it must fail, not stop a batch).
    n_frames : int
        Frames per sequence (12 fps).
    seed : int

    Returns
    -------
    dict
        The content of ``root/truth.json``: per experiment the true velocity (or L and
        energy), per sample the law velocity, the offset and the pixel scale.
    """
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    base = Scene()
    D = base.plate.D
    cal_dir = root / "calibration"
    cal_dir.mkdir(exist_ok=True)
    tifffile.imwrite(cal_dir / "disk.tif", render_disk((64, 64), _DISK_MM, _PX_PER_MM,
                                                       rng=int(rng.integers(1 << 31))))
    truth: dict = {"offset_J_m2": offset_J_m2, "noise_rel": noise_rel,
                   "px_per_mm": _PX_PER_MM, "disk_diameter_mm": _DISK_MM,
                   "samples": {}, "experiments": {}}
    for w, Ea in samples:
        sample = f"W{round(w * 1e3)}-Ea{round(Ea * 1e3)}"
        v_law = float(velocity_2d(Ea + offset_J_m2, base.adhesion.z0, base.fluid.eta, D, w))
        truth["samples"][sample] = {"width_m": w, "Ea_J_m2": Ea, "velocity_law_m_s": v_law}
        for c in range(1, cycles + 1):
            v = v_law * (1.0 + noise_rel * float(rng.standard_normal()))
            _render_wave(root / sample / f"cycle{c}", sample, c, w, Ea, v, n_frames, rng)
            truth["experiments"][f"{sample}/cycle{c}"] = {
                "sample": sample, "kind": "wave", "cycle": c, "velocity_m_s": v}
    for i, t in enumerate(blade_times_s):
        truth["experiments"][f"blade/t{i + 1}"] = _render_blade(root / "blade" / f"t{i + 1}",
                                                                i + 1, t, rng)
    if corrupted:
        _render_corrupted(root / "BROKEN" / "cycle1")
        truth["experiments"]["BROKEN/cycle1"] = {"sample": "BROKEN", "kind": "wave",
                                                 "corrupted": True}
    (root / "truth.json").write_text(json.dumps(truth, indent=1) + "\n", encoding="utf-8")
    return truth
