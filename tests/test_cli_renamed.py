"""Renamed options (docs/design.md, "one pixel scale"): the new flags, and the old spellings
kept for one release, which give the same result and one warning line on stderr."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import tifffile
from typer.testing import CliRunner

from bondlab.cli import app
from bondlab.synth.blade import render_stopped_front

FIXTURES = Path(__file__).resolve().parents[1] / "fixtures"
runner = CliRunner()


def _run(args):
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout), res.stderr.strip().splitlines()


def _warned(lines, old, new):
    return lines == [f"warning: {old} is deprecated and will be removed in the next release; "
                     f"use {new}"]


def test_track_px_mm_is_mm_per_px():
    seq = str(FIXTURES / "wave_tif16")
    new, quiet = _run(["track", seq, "--mm-per-px", "0.1", "--json"])
    old, warned = _run(["track", seq, "--px-mm", "0.1", "--json"])
    assert quiet == [] and _warned(warned, "--px-mm", "--mm-per-px")
    cal_new, cal_old = new["metadata"].pop("calibration"), old["metadata"].pop("calibration")
    assert new == old
    assert cal_new["source"] == "--mm-per-px" and cal_old["source"] == "--px-mm"
    # one scale, every unit: 0.1 mm per pixel is 10 pixels per mm
    for cal in (cal_new, cal_old):
        assert cal["mm_per_px_x"] == pytest.approx(0.1, rel=1e-15)
        assert cal["px_per_mm_x"] == cal["px_mm_x"] == pytest.approx(10.0, rel=1e-15)


def test_lc_metres_and_old_millimetre_flags(tmp_path):
    image = tmp_path / "stopped.tif"
    tifffile.imwrite(image, render_stopped_front(0.04, rows=40, rng=1).image)
    base = ["lc", str(image), "--tb", "310e-6", "--json"]
    new, quiet = _run([*base, "--mm-per-px", "0.05", "--b", "1.2e-3", "--b-u", "0.1e-3"])
    old, warned = _run([*base, "--px-mm", "0.05", "--b-mm", "1.2", "--b-u-mm", "0.1"])
    assert quiet == [] and len(warned) == 3
    assert _warned(warned[:1], "--px-mm", "--mm-per-px")
    assert new == old
    assert new["b_m"] == pytest.approx(1.2e-3, rel=1e-12)
    assert new["L_m"] == pytest.approx(new["Lc_m"] + new["a_m"] + 1.2e-3, rel=1e-12)
    default, _ = _run([*base, "--mm-per-px", "0.05"])
    assert default["b_m"] == pytest.approx(1e-3, rel=1e-12)


@pytest.mark.parametrize(("new_args", "old_args"), [
    (["--length", "0.06", "--length-u", "1e-3", "--ee-u-rel", "0.02"],
     ["--L", "0.06", "--L-u", "1e-3", "--Ee-u-rel", "0.02"]),
    (["--lc", "0.058", "--lc-u", "0.4e-3", "--material", "custom", "--modulus", "160e9",
      "--nu", "0.28"],
     ["--Lc", "0.058", "--Lc-u", "0.4e-3", "--material", "custom", "--E", "160e9",
      "--nu", "0.28"]),
])
def test_energy_lower_case_flags(new_args, old_args):
    base = ["energy", "--tb", "310e-6", "--json"]
    new, quiet = _run([*base, *new_args])
    old, warned = _run([*base, *old_args])
    assert quiet == [] and len(warned) == 3
    assert all(line.startswith("warning: --") for line in warned)
    assert new == old
    assert new["energy_J_m2"] > 0


def test_energy_defaults_unchanged():
    out, _ = _run(["energy", "--tb", "310e-6", "--length", "0.06", "--json"])
    rows = {r["input"]: r for r in out["budget"]}
    assert rows["L"]["u"] == pytest.approx(0.7e-3, rel=1e-15)
    assert rows["Ee"]["u"] == pytest.approx(0.01 * rows["Ee"]["value"], rel=1e-12)


def test_design_ea_flag():
    base = ["design", "thesis_beam", "--screen-only", "--json"]
    new, quiet = _run([*base, "--ea", "0.05"])
    old, warned = _run([*base, "--Ea", "0.05"])
    assert quiet == [] and _warned(warned, "--Ea", "--ea")
    for out in (new, old):  # timings
        for key in [k for k in out if k.endswith(("wall_s", "cpu_s"))]:
            del out[key]
    assert new == old
    scene_default, _ = _run(base)
    assert scene_default != new  # the flag reaches the screen
