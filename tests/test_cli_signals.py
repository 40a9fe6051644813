"""Signals: Ctrl-C during `bondlab batch` (stop, save, resume) and SIGTERM during
`bondlab track --out` (nothing left behind). Real subprocesses, real signals."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from bondlab.batch import run_batch
from bondlab.synth.campaign import render_campaign

FIXTURES = Path(__file__).resolve().parents[1] / "fixtures"

# The batch in a subprocess; its second experiment marks that it has started, then waits
# (up to 120 s) so the test's SIGINT lands while it runs, whatever the machine's speed.
# The test waits for the mark, not for the first result. The child gets SIGINT's default
# action back (``_default_sigint``): a test run started in the background of a shell
# without job control inherits SIGINT ignored, and the child would never see Ctrl-C.
_BATCH_SCRIPT = """
import os, sys, time
from pathlib import Path
import bondlab.batch as batch
from bondlab.cli import main

original = batch.process_experiment
calls = []

def slow_second(*args, **kwargs):
    calls.append(args[0])
    if len(calls) == 2:  # the test sends SIGINT meanwhile
        Path(os.environ["BONDLAB_TEST_MARK"]).touch()
        for _ in range(1200):
            time.sleep(0.1)
    return original(*args, **kwargs)

batch.process_experiment = slow_second
sys.argv = ["bondlab", "batch", *sys.argv[1:]]
main()
"""

# track --out in a subprocess; the second PNG write sends SIGTERM to its own process
# half-way through writing the temp file.
_TRACK_SCRIPT = """
import os, signal, sys
from matplotlib.figure import Figure
from bondlab.cli import main

original = Figure.savefig
calls = []

def savefig(self, fname, *args, **kwargs):
    calls.append(fname)
    if len(calls) == 2:
        with open(fname, "wb") as fh:
            fh.write(b"half a PNG")
        os.kill(os.getpid(), signal.SIGTERM)
    return original(self, fname, *args, **kwargs)

Figure.savefig = savefig
sys.argv = ["bondlab", "track", *sys.argv[1:]]
main()
"""


def _default_sigint():
    """Child's pre-exec: SIGINT to its default action (Python then installs its handler)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _env():
    env = dict(os.environ)
    root = str(Path(__file__).resolve().parents[1])
    env["PYTHONPATH"] = root + os.pathsep + env.get("PYTHONPATH", "")
    return env


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    root = tmp_path_factory.mktemp("campaign")
    render_campaign(root, samples=[(0.02, 0.04)], cycles=3, blade_times_s=(), n_frames=10,
                    seed=7)
    return root


def test_ctrl_c_stops_the_batch_saves_what_finished_and_resumes(campaign, tmp_path):
    out = tmp_path / "out"
    mark = tmp_path / "second_started"
    proc = subprocess.Popen([sys.executable, "-c", _BATCH_SCRIPT, str(campaign), "--out",
                             str(out), "--workers", "1"],
                            env={**_env(), "BONDLAB_TEST_MARK": str(mark)}, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            preexec_fn=_default_sigint)
    first = out / "experiments" / "W20-Ea40__cycle1" / "result.json"
    deadline = time.monotonic() + 120
    while not mark.is_file() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert mark.is_file() and first.is_file(), proc.communicate()
    proc.send_signal(signal.SIGINT)
    try:
        stdout, stderr = proc.communicate(timeout=120)
    finally:  # a hung child must not leak its pipes into the next test
        if proc.poll() is None:
            proc.kill()
            proc.communicate()

    assert proc.returncode == 130, stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    assert lines[0].startswith("interrupted: 1 of 3 experiments")
    assert f"resume with: bondlab batch {campaign} --out {out} --workers 1" in lines[0]
    assert stdout == ""
    # the tables hold what finished, nothing else; the stopped experiment left nothing
    meta = json.loads((out / "batch.json").read_text())
    assert meta["interrupted"] is True and meta["ran"] == 1
    assert set(pd.read_csv(out / "results.csv")["experiment"]) == {"W20-Ea40/cycle1"}
    assert sorted(p.parent.name for p in out.glob("experiments/*/result.json")) == [
        "W20-Ea40__cycle1"]
    assert not list(out.rglob(".*"))  # no temp file

    resumed = run_batch(campaign, out, workers=1, progress=False)
    assert (resumed.metadata["ran"], resumed.skipped) == (2, 1)
    reference = run_batch(campaign, tmp_path / "reference", workers=1, progress=False)
    cols = ["experiment", "line", "status", "velocity_m_s", "velocity_u_m_s"]
    pd.testing.assert_frame_equal(resumed.results[cols], reference.results[cols])
    assert resumed.results.groupby("experiment").size().eq(3).all()  # nothing twice
    pd.testing.assert_frame_equal(pd.read_csv(out / "samples.csv"),
                                  pd.read_csv(tmp_path / "reference" / "samples.csv"))


def test_sigterm_during_track_out_leaves_nothing(tmp_path):
    out = tmp_path / "made" / "track"
    proc = subprocess.run([sys.executable, "-c", _TRACK_SCRIPT, str(FIXTURES / "wave_tif16"),
                           "--mm-per-px", "0.1", "--out", str(out)], env=_env(), text=True,
                          capture_output=True, timeout=300)
    assert proc.returncode == 128 + signal.SIGTERM, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("terminated by signal 15"), proc.stderr
    # the temp PNG, the tables written before it and the folders the run made: all gone
    assert not (tmp_path / "made").exists(), sorted((tmp_path / "made").rglob("*"))
    assert list(tmp_path.iterdir()) == []
