"""Every command's ``--json`` is strict JSON (no NaN/Infinity tokens), and the files they
write have ordinary permissions (0666 & ~umask, 0644 under the usual umask)."""

import json
import math
import os
import stat
from pathlib import Path

import pytest
import tifffile
from typer.testing import CliRunner

from bondlab._files import json_ready, json_text
from bondlab.cli import app
from bondlab.synth.blade import render_stopped_front
from bondlab.synth.campaign import render_campaign

FIXTURES = Path(__file__).resolve().parents[1] / "fixtures"
runner = CliRunner()


def _refuse(token):
    raise AssertionError(f"non-standard JSON token {token}")


def strict(text: str):
    """Parse as a standard parser would: NaN, Infinity and -Infinity are errors."""
    return json.loads(text, parse_constant=_refuse)


def _json(args):
    res = runner.invoke(app, [*args, "--json"])
    assert res.exit_code == 0, res.output
    return strict(res.stdout)


def _mode_ok(path: Path) -> bool:
    umask = os.umask(0)
    os.umask(umask)
    return stat.S_IMODE(path.stat().st_mode) == 0o666 & ~umask


def test_serialiser_writes_null_for_non_finite_numbers():
    value = {"a": math.inf, "b": [-math.inf, math.nan, 1.5], "c": (2, "x")}
    assert json_ready(value) == {"a": None, "b": [None, None, 1.5], "c": [2, "x"]}
    assert strict(json_text(value)) == {"a": None, "b": [None, None, 1.5], "c": [2, "x"]}


def test_laws_and_simulate_on_an_infinitely_wide_plate():
    laws = _json(["laws", "model/scenes/thesis_beam_1d.toml"])
    assert "w_over_d" in laws and laws["w_over_d"] is None  # w = inf: documented null
    assert laws["v1D_m_s"] > 0
    sim = _json(["simulate", "model/scenes/thesis_beam_1d.toml"])
    assert sim["velocity_m_s"] > 0
    assert _json(["simulate", "thesis_blade", "--model", "law"])["L_m"] > 0


def test_info_track_energy_are_strict():
    seq = str(FIXTURES / "wave_tif16")
    assert _json(["info", seq])["frames"] > 0
    track = _json(["track", seq, "--mm-per-px", "0.1"])
    assert track["velocity_m_s"] > 0
    for args in (["--length", "0.06"], ["--lc", "0.058"], ["--length", "0.06", "--budget",
                                                           "mc", "--draws", "2000"]):
        assert _json(["energy", "--tb", "310e-6", *args])["energy_J_m2"] > 0


def test_lc_out_files_are_ordinary_files(tmp_path):
    image = tmp_path / "stopped.tif"
    tifffile.imwrite(image, render_stopped_front(0.04, rows=40, rng=1).image)
    out = _json(["lc", str(image), "--mm-per-px", "0.05", "--tb", "310e-6", "--out",
                 str(tmp_path / "o")])
    assert out["L_m"] == pytest.approx(0.04, abs=1e-3)
    files = [Path(f) for f in out["files"]]
    assert {f.name for f in files} == {"stopped_lc.png", "stopped_lc_lines.csv"}
    assert all(_mode_ok(f) for f in files)
    assert sorted(p.name for p in (tmp_path / "o").iterdir()) == sorted(f.name for f in files)


def test_batch_and_compare_are_strict_and_unbonded_png_is_ordinary(tmp_path):
    root = tmp_path / "c"
    render_campaign(root, samples=[(0.02, 0.04)], cycles=1, blade_times_s=(600.0,),
                    n_frames=8, seed=3)
    out = tmp_path / "o"
    data = _json(["batch", str(root), "--out", str(out), "--workers", "1"])
    assert data["experiments"] == 2 and data["failed"] == []
    png = next(out.glob("experiments/*/unbonded.png"))
    assert _mode_ok(png) and _mode_ok(out / "results.csv")
    for record in [out / "batch.json", *out.glob("experiments/*/result.json")]:
        strict(record.read_text())
    spec = tmp_path / "EXPERIMENTS.toml"
    spec.write_text('results = "o/samples.csv"\nmodel = "law"\n'
                    '[[experiment]]\nid = "w10"\nvelocity_m_s = 0.02\nvelocity_u_m_s = 0.001\n'
                    'set = ["plate.width=0.01"]\n'
                    '[[experiment]]\nid = "wide"\nvelocity_m_s = 0.012\n'
                    'velocity_u_m_s = 0.001\nset = ["plate.width=inf"]\n'
                    '[[free]]\nkey = "adhesion.Ea"\n')
    comp = _json(["compare", str(spec)])
    assert comp["fit"]["success"] is True
    wide = next(e for e in comp["experiments"] if e["experiment"] == "wide")
    assert wide["width_m"] is None  # inf → null
    assert comp["fit"]["uncertainties"]["adhesion.Ea_offset"] > 0
