"""The HTML report: self-contained (every <img> a valid PNG data: URI), opens in Chromium."""

import base64
import shutil
import subprocess
from html.parser import HTMLParser

import cv2
import numpy as np
import pytest

from bondlab.batch import run_batch
from bondlab.compare import ComparisonSpec, FreeParameter, compare, measurements_from_samples
from bondlab.params import load_scene
from bondlab.report.html import build_report
from bondlab.synth.campaign import render_campaign

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


class _Images(HTMLParser):
    def __init__(self):
        super().__init__()
        self.srcs, self.headings, self._in_h2 = [], [], False

    def handle_starttag(self, tag, attrs):
        if tag == "img":
            self.srcs.append(dict(attrs).get("src", ""))
        self._in_h2 = tag == "h2"

    def handle_data(self, data):
        if self._in_h2:
            self.headings.append(data)
            self._in_h2 = False


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    root = tmp_path_factory.mktemp("campaign")
    render_campaign(root, samples=[(0.01, 0.04), (0.02, 0.04), (0.02, 0.06)], cycles=2,
                    blade_times_s=(60.0, 6000.0), corrupted=True, n_frames=10, seed=11)
    out = tmp_path_factory.mktemp("out")
    batch = run_batch(root, out / "batch", workers=1, progress=False)
    base = load_scene("thesis_beam")
    comp = compare(ComparisonSpec(base, measurements_from_samples(batch.samples, base),
                                  [FreeParameter("adhesion.Ea")]))
    path = build_report(batch, out / "report.html", comparison=comp)
    return path


def test_every_image_is_an_embedded_png(report):
    text = report.read_text(encoding="utf-8")
    parser = _Images()
    parser.feed(text)
    assert len(parser.srcs) >= 9  # 3 samples x (chronograph, x/v) + v(w), v(Ea), v/v0 ...
    for src in parser.srcs:
        assert src.startswith("data:image/png;base64,")
        data = base64.b64decode(src.split(",", 1)[1], validate=True)
        assert data.startswith(PNG_SIGNATURE)
        img = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED)
        assert img is not None and img.shape[0] > 50 and img.shape[1] > 50
        assert float(np.std(img)) > 1.0  # not a blank picture
    for heading in ("Summary", "Velocity vs width", "Velocity vs Ea", "v/v0 vs w/d",
                    "Energy budgets", "L(t) → Ea(t)", "Model chosen for each scene"):
        assert heading in parser.headings
    assert "src=\"http" not in text and "<link" not in text  # no external resources


def test_report_lists_failure_fit_and_model_cost(report):
    text = report.read_text(encoding="utf-8")
    assert "BROKEN/cycle1" in text and "Failed experiments" in text
    assert "adhesion.Ea_offset" in text
    assert "predicted cost (s)" in text and "flat uniform beam" in text


def _chromium():
    for name in ("chromium", "chromium-browser", "google-chrome", "chrome", "headless_shell"):
        path = shutil.which(name)
        if path:
            return path
    return None


@pytest.mark.skipif(_chromium() is None,
                    reason="no chromium/google-chrome executable on PATH: the HTML itself "
                           "is checked by test_every_image_is_an_embedded_png")
def test_opens_in_headless_chromium(report, tmp_path):
    exe = _chromium()
    probe = tmp_path / "probe.html"
    probe.write_text(report.read_text(encoding="utf-8").replace(
        "</body>", "<script>window.addEventListener('load',()=>{document.body.setAttribute("
        "'data-broken',[...document.images].filter(i=>!i.complete||i.naturalWidth===0)"
        ".length)});</script></body>"), encoding="utf-8")
    common = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
              "--virtual-time-budget=3000"]
    dom = subprocess.run([*common, "--dump-dom", probe.as_uri()], capture_output=True,
                         text=True, timeout=60, check=True).stdout
    assert 'data-broken="0"' in dom
    shot = tmp_path / "shot.png"
    subprocess.run([*common, f"--screenshot={shot}", "--window-size=1200,2000",
                    report.as_uri()], capture_output=True, timeout=60, check=True)
    img = cv2.imread(str(shot))
    assert img is not None and float(np.std(img)) > 5.0
