"""``python -m bondlab.synth fixtures [DIR]``: regenerate the small committed fixtures.

Writes (deterministic, < 1 MB in all):

* ``DIR/wave_tif16/``: 16-bit TIFF frames, tab-separated ``index seconds`` timestamps,
  10 % dropped frames in runs, timestamp jitter, one particle bubble;
* ``DIR/wave_png8/``: 8-bit PNG frames, ``index HH:MM:SS,ffffff`` timestamps with a
  semicolon and a decimal comma, crossing midnight; tilted, curved front, one cavity;
* ``DIR/disk.tif`` + ``DIR/disk.json``: a calibration disk with unequal px_per_mm_x/px_per_mm_y.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import tifffile

from bondlab.synth.disk import render_disk
from bondlab.synth.scene import WaveSpec
from bondlab.synth.sequence import render_sequence

__all__ = ["DISK_FIXTURE", "FIXTURE_SPECS", "main", "write_fixtures"]

#: The wave fixtures, by folder name.
FIXTURE_SPECS = {
    "wave_tif16": WaveSpec(
        name="wave", shape=(64, 200), n_frames=24, fps=12.0, velocity_m_s=0.02,
        px_per_mm_x=10.0, drop_fraction=0.1, drop_run_max=2, jitter_s=0.002,
        bubbles=((3e-3, 3.2e-3, 0.5e-3, 1.5e-6),), seed=1,
    ),
    "wave_png8": WaveSpec(
        name="ir", shape=(60, 160), n_frames=16, fps=12.0, velocity_m_s=0.015,
        px_per_mm_x=8.0, px_per_mm_y=8.4, bit_depth=8, ext="png", tilt_rad=0.03, bow_m=0.2e-3,
        cavities=((3.0e-3, 3.6e-3, 10e-6),), timestamp_layout="index clock",
        separator=";", decimal_comma=True, clock_start_s=86399.5, seed=2,
    ),
}
#: The calibration disk fixture: render_disk keyword arguments.
DISK_FIXTURE: dict[str, Any] = {
    "shape": (160, 180), "diameter_mm": 10.0, "px_per_mm_x": 12.0,
    "px_per_mm_y": 12.3,
    "blur_px": 1.5, "noise_rel": 0.01, "bit_depth": 16, "rng": 3,
}


def write_fixtures(root: str | Path) -> list[Path]:
    """Write every fixture under ``root``; return the paths written (folders and files)."""
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    written = []
    for folder, spec in FIXTURE_SPECS.items():
        render_sequence(spec, root / folder)
        written.append(root / folder)
    tifffile.imwrite(root / "disk.tif", render_disk(**DISK_FIXTURE), photometric="minisblack")
    (root / "disk.json").write_text(json.dumps(DISK_FIXTURE, indent=1) + "\n")
    written += [root / "disk.tif", root / "disk.json"]
    return written


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point."""
    parser = argparse.ArgumentParser(prog="python -m bondlab.synth")
    sub = parser.add_subparsers(dest="command", required=True)
    fixtures = sub.add_parser("fixtures", help="regenerate the committed fixtures")
    fixtures.add_argument("dir", nargs="?", default="fixtures", help="output folder")
    args = parser.parse_args(argv)
    for path in write_fixtures(args.dir):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
