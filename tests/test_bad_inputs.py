"""The bad-input campaign (issue 15): every command refuses bad or hostile input cleanly.

Each row of :data:`CASES` is a command line, its expected exit code and a piece of text
(the field, key, option or file at fault) that the one stderr line must contain. For
every row the test checks that

* the exit code is the expected one (2: bad input, 3: a fit that cannot be a result);
* stderr is exactly one line and names the field; stdout is empty;
* nothing is left behind: an ``--out`` folder the command was to create does not exist
  afterwards (nor its parent), an existing folder is unchanged;
* the input files are unchanged (SHA-256 of every input file before and after).

Commands run in-process through Typer's ``CliRunner``; Click ≥ 8.2 keeps ``stderr``
apart from ``stdout`` (``mix_stderr`` is gone), so ``result.stderr`` is the error line
alone. Every bad input here is refused before any model, tracker or render runs.
"""

from __future__ import annotations

import hashlib
import shutil
import subprocess
from pathlib import Path

import cv2
import numpy as np
import pytest
import tifffile
from typer.testing import CliRunner

from bondlab.cli import app
from bondlab.synth.blade import render_stopped_front

FIXTURES = Path(__file__).resolve().parents[1] / "fixtures"
runner = CliRunner()

_COMPARE_EXPERIMENTS = """
[[experiment]]
id = "w20"
velocity_m_s = 0.014
velocity_u_m_s = 0.001
set = ["plate.width=0.02"{extra}]
[[experiment]]
id = "w10"
velocity_m_s = 0.017
velocity_u_m_s = 0.001
set = ["plate.width=0.01"{extra}]
"""

_COMPARE_FILES = {
    "cmp_key": '[[free]]\nkey = "adhesion.Eaa"\n' + _COMPARE_EXPERIMENTS.format(extra=""),
    "cmp_section": '[[free]]\nkey = "glue.Ea"\n' + _COMPARE_EXPERIMENTS.format(extra=""),
    "cmp_ea0": '[[free]]\nkey = "adhesion.Ea"\nkind = "scale"\n'
               + _COMPARE_EXPERIMENTS.format(extra=', "adhesion.Ea=0"'),
    "cmp_kind": '[[free]]\nkey = "adhesion.Ea"\nkind = "twice"\n'
                + _COMPARE_EXPERIMENTS.format(extra=""),
    "cmp_bounds": '[[free]]\nkey = "adhesion.Ea"\nbounds = [0.1, -0.1]\n'
                  + _COMPARE_EXPERIMENTS.format(extra=""),
    "cmp_initial": '[[free]]\nkey = "adhesion.Ea"\ninitial = "zero"\n'
                   + _COMPARE_EXPERIMENTS.format(extra=""),
    "cmp_flat": 'model = "law"\n[[free]]\nkey = "gravity.g"\nkind = "scale"\n'
                + _COMPARE_EXPERIMENTS.format(extra=""),
    "cmp_none": 'scene = "thesis_beam"\n',
    "cmp_velocity": '[[experiment]]\nid = "a"\nvelocity_m_s = "fast"\nvelocity_u_m_s = 0.001\n',
    "cmp_u0": '[[experiment]]\nid = "a"\nvelocity_m_s = 0.014\nvelocity_u_m_s = 0.0\n',
    "cmp_nan": '[[experiment]]\nid = "a"\nvelocity_m_s = nan\nvelocity_u_m_s = 0.001\n',
    "cmp_top": 'colour = "red"\n' + _COMPARE_EXPERIMENTS.format(extra=""),
    "cmp_scene": 'scene = 5\n' + _COMPARE_EXPERIMENTS.format(extra=""),
    "cmp_results": 'results = "missing.csv"\n',
    "cmp_set": 'set = ["adhesion.z0=-1"]\n' + _COMPARE_EXPERIMENTS.format(extra=""),
    "cmp_few": '[[free]]\nkey = "adhesion.Ea"\n[[experiment]]\nid = "a"\n'
               'velocity_m_s = 0.014\nvelocity_u_m_s = 0.001\n',
    "cmp_ok": _COMPARE_EXPERIMENTS.format(extra=""),
}
_SCENE_FILES = {
    "scene_syntax": "[plate\nE = 1\n",
    "scene_key": "[plate]\ncolour = 1\n",
    "scene_section": "[glue]\nEa = 1\n",
    "scene_ea0": "[adhesion]\nEa = 0.0\n",
    "scene_type": '[plate]\nE = "hard"\n',
    "scene_nan": "[fluid]\neta = nan\n",
}
_EXPERIMENT = 'sample = "a"\n[calibration]\nmm_per_px = 0.2\n'


def _timestamps(folder: Path, edit) -> None:
    path = folder / "wave.txt"
    lines = path.read_text().splitlines()
    path.write_text("\n".join(edit(lines)) + "\n")


def _swap_frames(lines, a=6, b=8):
    rows = {ln.split("\t")[0]: i for i, ln in enumerate(lines) if not ln.startswith("#")}
    ia, ib = rows[str(a)], rows[str(b)]
    ta, tb = lines[ia].split("\t")[1], lines[ib].split("\t")[1]
    lines[ia], lines[ib] = f"{a}\t{tb}", f"{b}\t{ta}"
    return lines


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    """Every input file of the campaign, in one folder (checksummed by each case)."""
    d = tmp_path_factory.mktemp("inputs")
    seq = d / "seq"
    shutil.copytree(FIXTURES / "wave_tif16", seq)
    for name, edit in {
        "eq": lambda ls: [ls[0]] + [f"{ln.split(chr(9))[0]}\t0.5" for ln in ls[1:]],
        "swapped": _swap_frames,
        "badline": lambda ls: [*ls[:4], "5 five o'clock", *ls[4:]],
    }.items():
        shutil.copytree(seq, d / name)
        _timestamps(d / name, edit)
    shutil.copytree(seq, d / "nostamps")
    (d / "nostamps" / "wave.txt").unlink()
    shutil.copytree(seq, d / "binstamps")
    (d / "binstamps" / "wave.txt").write_bytes(b"\x00\x01\x02garbage\x00")
    (d / "noframes").mkdir()
    (d / "noframes" / "notes.txt").write_text("nothing here\n")

    rng = np.random.default_rng(15)
    tifffile.imwrite(d / "stack.tif", rng.integers(0, 65535, (5, 64, 64)).astype(np.uint16))
    data = (d / "stack.tif").read_bytes()
    (d / "trunc.tif").write_bytes(data[: len(data) // 2])
    (d / "garbage.avi").write_bytes(rng.integers(0, 256, 5000, dtype=np.uint8).tobytes())
    writer = cv2.VideoWriter(str(d / "ok.avi"), cv2.VideoWriter_fourcc(*"MJPG"), 10,
                             (64, 48), False)
    for k in range(10):
        writer.write(np.full((48, 64), 20 * k, np.uint8))
    writer.release()
    video = bytearray((d / "ok.avi").read_bytes())
    (d / "ok.avi").unlink()
    video[300:-300:7] = rng.integers(0, 256, len(video[300:-300:7]), dtype=np.uint8).tobytes()
    (d / "corrupt.avi").write_bytes(bytes(video))
    (d / "movie.mkv").write_bytes(b"not a video")

    tifffile.imwrite(d / "blade.tif", render_stopped_front(0.04, rows=40, rng=1).image)
    blade = (d / "blade.tif").read_bytes()
    (d / "blade_cut.tif").write_bytes(blade[: len(blade) // 3])
    tifffile.imwrite(d / "blank.tif", np.full((40, 300), 1000, np.uint16))
    (d / "picture.gif").write_bytes(b"GIF89a")

    for name, text in {**_SCENE_FILES, **_COMPARE_FILES}.items():
        (d / f"{name}.toml").write_text(text)
    (d / "root" / "e1").mkdir(parents=True)
    (d / "root" / "e1" / "experiment.toml").write_text(_EXPERIMENT)
    (d / "empty_root").mkdir()
    (d / "afile.txt").write_text("I am a file, not a folder\n")

    ro = d / "ro"
    ro.mkdir()
    immutable = shutil.which("chattr") is not None and subprocess.run(
        ["chattr", "+i", str(ro)], capture_output=True).returncode == 0
    paths = {name: p for name, p in (
        ("seq", seq), *((n, d / n) for n in ("eq", "swapped", "badline", "nostamps",
                                             "binstamps", "noframes", "root", "empty_root")),
        *((p.stem, p) for p in d.glob("*.*")),
    )}
    paths.update(disk=FIXTURES / "disk.tif", ro=ro if immutable else None, inputs=d)
    yield paths
    if immutable:
        subprocess.run(["chattr", "-i", str(ro)], check=False)


def _digest(folder: Path) -> dict[str, str]:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


TRACK = ["track", "{seq}", "--mm-per-px", "0.1"]
LC = ["lc", "{blade}", "--mm-per-px", "0.05", "--tb", "310e-6"]
ENERGY = ["energy", "--tb", "310e-6"]

#: (id, command line, expected exit code, text the stderr line must contain)
CASES = [
    # -- info --------------------------------------------------------------------------
    ("info-missing", ["info", "{inputs}/nothing"], 2, "path"),
    ("info-extension", ["info", "{movie}"], 2, "movie.mkv"),
    ("info-garbage-avi", ["info", "{garbage}", "--fps", "10"], 2, "garbage.avi"),
    ("info-corrupt-avi", ["info", "{corrupt}", "--fps", "10"], 2, "corrupt.avi"),
    ("info-truncated-stack", ["info", "{trunc}", "--fps", "10"], 2, "complete multi-page"),
    ("info-stack-no-fps", ["info", "{stack}"], 2, "fps"),
    ("info-stack-fps-0", ["info", "{stack}", "--fps", "0"], 2, "fps"),
    ("info-stack-fps-nan", ["info", "{stack}", "--fps", "nan"], 2, "fps"),
    ("info-equal-times", ["info", "{eq}"], 2, "line 3"),
    ("info-backwards-times", ["info", "{swapped}"], 2, "frame 7"),
    ("info-bad-line", ["info", "{badline}"], 2, "line 5"),
    ("info-binary-stamps", ["info", "{binstamps}"], 2, "wave.txt"),
    ("info-no-stamps-no-fps", ["info", "{nostamps}"], 2, "fps"),
    ("info-no-frames", ["info", "{noframes}"], 2, "noframes"),
    ("info-fps-word", ["info", "{stack}", "--fps", "fast"], 2, "--fps"),
    # -- track -------------------------------------------------------------------------
    ("track-no-scale", ["track", "{seq}"], 2, "--mm-per-px/--calib"),
    ("track-both-scales", [*TRACK, "--calib", "{disk}"], 2, "--mm-per-px/--calib"),
    ("track-px-0", ["track", "{seq}", "--mm-per-px", "0"], 2, "--mm-per-px"),
    ("track-px-nan", ["track", "{seq}", "--mm-per-px", "nan"], 2, "--mm-per-px"),
    ("track-px-inf", ["track", "{seq}", "--mm-per-px", "inf"], 2, "--mm-per-px"),
    ("track-calib-no-diameter", ["track", "{seq}", "--calib", "{disk}"], 2, "--diameter-mm"),
    ("track-direction", [*TRACK, "--direction", "up"], 2, "direction"),
    ("track-roi-3", [*TRACK, "--roi", "1,2,3"], 2, "roi"),
    ("track-roi-words", [*TRACK, "--roi", "a,b,c,d"], 2, "--roi"),
    ("track-window", [*TRACK, "--window", "soon"], 2, "--window"),
    ("track-out-proc", [*TRACK, "--out", "/proc/bondlab/x"], 2, "--out"),
    ("track-out-readonly", [*TRACK, "--out", "{ro}/x"], 2, "--out"),
    ("track-out-immutable", [*TRACK, "--out", "{ro}"], 2, "--out"),
    ("track-out-is-input", [*TRACK, "--out", "{seq}"], 2, "--out"),
    ("track-out-is-file", [*TRACK, "--out", "{afile}"], 2, "--out"),
    ("track-equal-times-out", ["track", "{eq}", "--mm-per-px", "0.1", "--out", "{out}"], 2,
     "line 3"),
    ("track-backwards-out", ["track", "{swapped}", "--mm-per-px", "0.1", "--out", "{out}"], 2,
     "frame 7"),
    ("track-garbage-avi-out", ["track", "{garbage}", "--fps", "10", "--mm-per-px", "0.1",
                               "--out", "{out}"], 2, "garbage.avi"),
    ("track-truncated-out", ["track", "{trunc}", "--fps", "10", "--mm-per-px", "0.1",
                             "--out", "{out}"], 2, "trunc.tif"),
    ("track-missing-seq", ["track", "{inputs}/nothing", "--mm-per-px", "0.1"], 2, "nothing"),
    ("track-px-word", ["track", "{seq}", "--mm-per-px", "small"], 2, "--mm-per-px"),
    ("track-old-px-0", ["track", "{seq}", "--px-mm", "0"], 2, "--px-mm: mm_per_px"),
    ("track-old-no-calib", ["track", "{seq}", "--px-mm", "0.1", "--calib", "{disk}"], 2,
     "--px-mm/--calib: scale: expected exactly one of --px-mm and --calib, got 'both' "
     "(warning: --px-mm is deprecated and will be removed in the next release; use "
     "--mm-per-px)"),
    ("track-old-and-new", [*TRACK, "--px-mm", "0.1"], 2, "--mm-per-px/--px-mm"),
    # -- lc ----------------------------------------------------------------------------
    ("lc-missing", ["lc", "{inputs}/none.tif", "--mm-per-px", "0.05", "--tb", "310e-6"], 2,
     "none.tif"),
    ("lc-extension", ["lc", "{picture}", "--mm-per-px", "0.05", "--tb", "310e-6"], 2,
     "picture.gif"),
    ("lc-truncated", ["lc", "{blade_cut}", "--mm-per-px", "0.05", "--tb", "310e-6"], 2,
     "blade_cut.tif"),
    ("lc-px-0", ["lc", "{blade}", "--mm-per-px", "0", "--tb", "310e-6"], 2,
     "--mm-per-px: mm_per_px"),
    ("lc-no-scale", ["lc", "{blade}", "--tb", "310e-6"], 2, "--mm-per-px"),
    ("lc-b-negative", [*LC, "--b", "-1e-3"], 2, "--b: b"),
    ("lc-old-px-0", ["lc", "{blade}", "--px-mm", "0", "--tb", "310e-6"], 2,
     "--px-mm: mm_per_px: expected a positive pixel size in mm per pixel, got 0.0 (warning: "
     "--px-mm is deprecated"),
    ("lc-old-and-new-b", [*LC, "--b", "1e-3", "--b-mm", "1.0"], 2, "--b/--b-mm"),
    ("lc-tb-0", ["lc", "{blade}", "--mm-per-px", "0.05", "--tb", "0"], 2, "tb"),
    ("lc-tb-nan", ["lc", "{blade}", "--mm-per-px", "0.05", "--tb", "nan"], 2, "tb"),
    ("lc-blade-side", [*LC, "--blade-side", "up"], 2, "blade_side"),
    ("lc-lines-0", [*LC, "--lines", "0"], 2, "lines"),
    ("lc-wavelength", [*LC, "--wavelength", "-1"], 2, "wavelength"),
    ("lc-no-blade", ["lc", "{blank}", "--mm-per-px", "0.05", "--tb", "310e-6", "--out", "{out}"],
     2, "blank.tif"),
    ("lc-out-proc", [*LC, "--out", "/proc/bondlab/x"], 2, "--out"),
    ("lc-out-immutable", [*LC, "--out", "{ro}"], 2, "--out"),
    ("lc-out-is-file", [*LC, "--out", "{afile}"], 2, "--out"),
    ("lc-no-tb", ["lc", "{blade}", "--mm-per-px", "0.05"], 2, "--tb"),
    # -- energy ------------------------------------------------------------------------
    ("energy-no-length", ENERGY, 2, "--length/--lc"),
    ("energy-both-lengths", [*ENERGY, "--length", "0.06", "--lc", "0.05"], 2, "--length/--lc"),
    ("energy-tb-0", ["energy", "--tb", "0", "--length", "0.06"], 2, "tb"),
    ("energy-L-negative", [*ENERGY, "--length", "-0.06"], 2, "L"),
    ("energy-L-nan", [*ENERGY, "--length", "nan"], 2, "L"),
    ("energy-material", [*ENERGY, "--length", "0.06", "--material", "unobtainium"], 2,
     "material"),
    ("energy-custom-no-E", [*ENERGY, "--length", "0.06", "--material", "custom"], 2, "--material"),
    ("energy-E-not-custom", [*ENERGY, "--length", "0.06", "--modulus", "1e9"], 2,
     "--modulus/--nu"),
    ("energy-old-L-negative", [*ENERGY, "--L", "-0.06"], 2,
     "--length: L: expected"),
    ("energy-old-and-new-L", [*ENERGY, "--L", "0.06", "--length", "0.06"], 2,
     "--length/--L"),
    ("energy-budget", [*ENERGY, "--length", "0.06", "--budget", "guess"], 2, "budget"),
    ("energy-wavelength", [*ENERGY, "--length", "0.06", "--wavelength", "0"], 2, "--wavelength"),
    ("energy-tw-inf", [*ENERGY, "--length", "0.06", "--tw", "inf"], 2, "tw"),
    ("energy-tb-word", ["energy", "--tb", "thin", "--length", "0.06"], 2, "--tb"),
    # -- laws --------------------------------------------------------------------------
    ("laws-missing", ["laws", "{inputs}/nothing.toml"], 2, "nothing.toml"),
    ("laws-syntax", ["laws", "{scene_syntax}"], 2, "syntax"),
    ("laws-unknown-key", ["laws", "{scene_key}"], 2, "plate.colour"),
    ("laws-unknown-section", ["laws", "{scene_section}"], 2, "glue"),
    ("laws-file-ea0", ["laws", "{scene_ea0}"], 2, "adhesion.Ea"),
    ("laws-file-type", ["laws", "{scene_type}"], 2, "plate.E"),
    ("laws-file-nan", ["laws", "{scene_nan}"], 2, "fluid.eta"),
    ("laws-ea0", ["laws", "thesis_beam_1d", "--set", "adhesion.Ea=0"], 2,
     "--set adhesion.Ea=0"),
    ("laws-ea-huge", ["laws", "thesis_beam", "--set", "adhesion.Ea=1e9"], 2, "adhesion.Ea"),
    ("laws-ea-nan", ["laws", "thesis_beam", "--set", "adhesion.Ea=nan"], 2,
     "--set adhesion.Ea=nan"),
    ("laws-z0-negative", ["laws", "thesis_beam", "--set", "adhesion.z0=-1e-9"], 2,
     "adhesion.z0"),
    ("laws-width-0", ["laws", "thesis_beam", "--set", "plate.width=0"], 2, "plate.width"),
    ("laws-nu", ["laws", "thesis_beam", "--set", "plate.nu=0.5"], 2, "plate.nu"),
    ("laws-eta-inf", ["laws", "thesis_beam", "--set", "fluid.eta=inf"], 2, "fluid.eta"),
    ("laws-E-word", ["laws", "thesis_beam", "--set", "plate.E=stiff"], 2, "plate.E"),
    ("laws-no-equals", ["laws", "thesis_beam", "--set", "adhesion.Ea"], 2, "adhesion.Ea"),
    ("laws-bad-section", ["laws", "thesis_beam", "--set", "glue.Ea=1"], 2, "glue.Ea"),
    ("laws-bow-inf", ["laws", "thesis_beam", "--set", "substrate.bow=inf"], 2,
     "substrate.bow"),
    # -- simulate ----------------------------------------------------------------------
    ("sim-ea0", ["simulate", "thesis_beam_1d", "--set", "adhesion.Ea=0", "--json"], 2,
     "--set adhesion.Ea=0"),
    ("sim-ea0-1d", ["simulate", "thesis_beam_1d", "--model", "1d", "--set",
                    "adhesion.Ea=0", "--json"], 2, "adhesion.Ea"),
    ("sim-model", ["simulate", "thesis_beam", "--model", "3d"], 2, "--model"),
    ("sim-beta-0", ["simulate", "thesis_beam", "--set", "adhesion.beta=0"], 2,
     "adhesion.beta"),
    ("sim-thick", ["simulate", "thesis_beam", "--set", "plate.thickness=1"], 2,
     "--set plate.thickness=1"),
    ("sim-t-end", ["simulate", "thesis_beam", "--set", "run.t_end=0"], 2, "run.t_end"),
    ("sim-profile", ["simulate", "thesis_beam", "--set", "initial.profile=square"], 2,
     "initial.profile"),
    ("sim-scenario", ["simulate", "thesis_beam", "--set", "scenario=fly"], 2, "scenario"),
    ("sim-shape", ["simulate", "thesis_beam", "--set", "substrate.shape=round"], 2,
     "substrate.shape"),
    ("sim-g-nan", ["simulate", "thesis_beam", "--set", "gravity.g=nan"], 2, "gravity.g"),
    ("sim-convergence-law", ["simulate", "thesis_beam", "--convergence", "--model", "law"],
     2, "--convergence"),
    ("sim-window", ["simulate", "thesis_beam_1d", "--model", "1d", "--window", "soon"], 2,
     "--window"),
    ("sim-out-proc", ["simulate", "thesis_beam", "--out", "/proc/bondlab/x"], 2, "--out"),
    ("sim-out-immutable", ["simulate", "thesis_beam", "--out", "{ro}/x"], 2, "--out"),
    ("sim-out-bad-scene", ["simulate", "{scene_ea0}", "--out", "{out}"], 2, "adhesion.Ea"),
    # -- compare -----------------------------------------------------------------------
    ("cmp-missing", ["compare", "{inputs}/nothing.toml"], 2, "nothing.toml"),
    ("cmp-free-key", ["compare", "{cmp_key}"], 2, "free[0].key"),
    ("cmp-free-section", ["compare", "{cmp_section}"], 2, "free[0].key"),
    ("cmp-ea0-scale", ["compare", "{cmp_ea0}", "--json"], 2, "adhesion.Ea=0"),
    ("cmp-free-kind", ["compare", "{cmp_kind}"], 2, "free[0].kind"),
    ("cmp-free-bounds", ["compare", "{cmp_bounds}"], 2, "bounds"),
    ("cmp-free-initial", ["compare", "{cmp_initial}"], 2, "initial"),
    ("cmp-not-identifiable", ["compare", "{cmp_flat}", "--json", "--out", "{out}"], 3,
     "gravity.g"),
    ("cmp-no-experiment", ["compare", "{cmp_none}"], 2, "experiment"),
    ("cmp-velocity-word", ["compare", "{cmp_velocity}"], 2, "velocity_m_s"),
    ("cmp-u-zero", ["compare", "{cmp_u0}"], 2, "velocity_u_m_s"),
    ("cmp-velocity-nan", ["compare", "{cmp_nan}"], 2, "velocity_m_s"),
    ("cmp-unknown-key", ["compare", "{cmp_top}"], 2, "colour"),
    ("cmp-scene-number", ["compare", "{cmp_scene}"], 2, "scene"),
    ("cmp-results-missing", ["compare", "{cmp_results}"], 2, "results"),
    ("cmp-set", ["compare", "{cmp_set}"], 2, "adhesion.z0=-1"),
    ("cmp-too-few", ["compare", "{cmp_few}"], 2, "cmp_few.toml: experiment"),
    ("cmp-model", ["compare", "{cmp_ok}", "--model", "3d"], 2, "model"),
    ("cmp-out-proc", ["compare", "{cmp_ok}", "--out", "/proc/bondlab/x"], 2, "--out"),
    ("cmp-out-immutable", ["compare", "{cmp_ok}", "--out", "{ro}"], 2, "--out"),
    # -- batch -------------------------------------------------------------------------
    ("batch-missing-root", ["batch", "{inputs}/nothing", "--out", "{out}"], 2, "ROOT"),
    ("batch-empty-root", ["batch", "{empty_root}", "--out", "{out}"], 2, "experiment.toml"),
    ("batch-out-is-root", ["batch", "{root}", "--out", "{root}"], 2, "--out"),
    ("batch-out-is-file", ["batch", "{root}", "--out", "{afile}"], 2, "--out"),
    ("batch-out-proc", ["batch", "{root}", "--out", "/proc/bondlab/x"], 2, "--out"),
    ("batch-out-immutable", ["batch", "{root}", "--out", "{ro}"], 2, "--out"),
    ("batch-workers-0", ["batch", "{root}", "--out", "{out}", "--workers", "0"], 2,
     "--workers"),
    ("batch-no-out", ["batch", "{root}"], 2, "--out"),
    ("batch-scheduler", ["batch", "{root}", "--out", "{out}", "--scheduler",
                         "tcp://localhost:notaport"], 2, "--scheduler"),
    # -- demo --------------------------------------------------------------------------
    ("demo-out-proc", ["demo", "/proc/bondlab/x"], 2, "OUT"),
    ("demo-out-immutable", ["demo", "{ro}/x"], 2, "OUT"),
    ("demo-out-is-file", ["demo", "{afile}"], 2, "OUT"),
    ("demo-workers-0", ["demo", "{out}", "--workers", "0"], 2, "--workers"),
    # -- the command line itself --------------------------------------------------------
    ("cli-unknown-command", ["trak", "{seq}"], 2, "trak"),
    ("cli-unknown-option", ["laws", "thesis_beam", "--colour", "red"], 2, "--colour"),
]


def test_the_campaign_is_large_enough():
    assert len(CASES) >= 60
    assert len({case[0] for case in CASES}) == len(CASES)
    commands = {case[1][0] for case in CASES}
    assert {"info", "track", "lc", "energy", "laws", "simulate", "compare", "batch",
            "demo"} <= commands


@pytest.mark.parametrize(("args", "code", "needle"), [c[1:] for c in CASES],
                         ids=[c[0] for c in CASES])
def test_bad_input_is_one_line_and_leaves_nothing(inputs, tmp_path, args, code, needle):
    if any("{ro}" in a for a in args) and inputs["ro"] is None:
        pytest.skip("chattr +i is not available here (no immutable folder)")
    out = tmp_path / "made" / "out"
    names = {k: v for k, v in inputs.items() if v is not None}
    argv = [a.format(out=out, **names) for a in args]
    before = _digest(inputs["inputs"])
    fixtures_before = _digest(FIXTURES)

    res = runner.invoke(app, argv)

    assert res.exit_code == code, (argv, res.output)
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1, res.stderr
    assert needle in lines[0], lines[0]
    assert lines[0].startswith(("error: ", "solver error: "))
    assert "Traceback" not in res.output and res.stdout == ""
    assert not (tmp_path / "made").exists(), sorted((tmp_path / "made").rglob("*"))
    assert not any(Path(inputs["ro"] or tmp_path).iterdir())
    assert _digest(inputs["inputs"]) == before
    assert _digest(FIXTURES) == fixtures_before


@pytest.mark.parametrize(("name", "needle"), [("corrupt.avi", "corrupt.avi: frames"),
                                              ("trunc.tif", "trunc.tif: file")])
def test_native_decoder_messages_stay_off_stderr(inputs, name, needle):
    """FFmpeg/OpenCV write on file descriptor 2 and tifffile logs: CliRunner cannot see
    either, a real process can."""
    import os
    import sys

    env = dict(os.environ)
    env["PYTHONPATH"] = str(FIXTURES.parent) + os.pathsep + env.get("PYTHONPATH", "")
    proc = subprocess.run([sys.executable, "-m", "bondlab.cli", "info",
                           str(inputs["inputs"] / name), "--fps", "10"], env=env,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], proc.stderr
