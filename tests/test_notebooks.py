"""The notebooks under notebooks/ execute (jupytext percent .py → nbclient), small and fast."""

from pathlib import Path

import pytest

jupytext = pytest.importorskip("jupytext")
nbclient = pytest.importorskip("nbclient")

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("*.py"))


def test_notebooks_found():
    assert {p.stem for p in NOTEBOOKS} >= {"quickstart", "velocity_vs_width",
                                           "adhesion_energy", "simulator_convergence",
                                           "design_rules"}


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_executes(path, tmp_path, monkeypatch):
    monkeypatch.setenv("JUPYTER_PLATFORM_DIRS", "1")  # no migration DeprecationWarning
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.chdir(tmp_path)
    nb = jupytext.read(path)
    client = nbclient.NotebookClient(nb, timeout=60, kernel_name="python3",
                                     resources={"metadata": {"path": str(tmp_path)}})
    client.execute()
    outputs = [o for cell in nb.cells if cell.cell_type == "code"
               for o in cell.get("outputs", [])]
    assert [o for o in outputs if o.get("output_type") == "error"] == []
    # no warning (or anything else) printed on the kernel's stderr
    assert [o["text"] for o in outputs if o.get("name") == "stderr"] == []
