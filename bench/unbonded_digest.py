"""A digest of measure_unbonded's results on 43 seeded rendered stopped fronts.

Run it against two versions of bondlab to show that a refactor left every result bit for
bit the same (the digest covers each result's JSON record, every line's row, the extrema,
the pixel size, and the text and field of the refusals)::

    PYTHONPATH=/path/to/old/tree python bench/unbonded_digest.py
    PYTHONPATH=$PWD python bench/unbonded_digest.py

It passes the keywords every version takes (``px_mm=``, ``b_mm=``, ``b_u_mm=``; deprecated
since issue 16, their warnings are silenced here). Prints the CPU time and the digest.
"""

from __future__ import annotations

import hashlib
import sys
import time
import warnings

import numpy as np

from bondlab.errors import InputError
from bondlab.synth.blade import render_stopped_front
from bondlab.vision.unbonded import measure_unbonded

#: (L (m), render_stopped_front keywords, measure_unbonded keywords over the defaults)
CASES: list[tuple[float, dict, dict]] = [
    (0.020, dict(noise_rel=0.04, bit_depth=8, blur_px=1.0, supersample=3, rows=90, rng=1), {}),
    (0.035, dict(noise_rel=0.02, blur_px=1.5, rows=90, rng=2, blade_side="left"), {}),
    (0.0625, dict(noise_rel=0.02, rows=60, rng=5), dict(lines=2)),
    (0.05, dict(front_sag_m=0.5e-3, noise_rel=0.02, rows=120, rng=9), dict(lines=3)),
    (0.05, dict(front_sag_m=0.3e-3, noise_rel=0.0, rows=60, supersample=2, rng=4),
     dict(b_u_mm=0.0)),
    (0.045, dict(px_mm=0.1, rows=40, noise_rel=0.0, supersample=2), dict(px_mm=0.1)),
    (0.03, dict(rows=40, noise_rel=0.01, rng=7), dict(lines=5, band_px=2, max_extrema=6)),
    (0.1, dict(noise_rel=0.01, bit_depth=8, blur_px=1.5, supersample=1, rows=90,
               blade_side="left", rng=11), dict(b_mm=0.7, b_u_mm=0.1)),
    (0.04, dict(coherence_gap_m=1e-8, rows=40, rng=1), {}),  # no fringe: refused
    (0.08, dict(px_mm=0.2, rows=40, rng=3), dict(px_mm=0.2)),
    (0.02, dict(px_mm=0.2, rows=40, rng=3), dict(px_mm=0.2)),
    (0.04, dict(rows=40, rng=1, blade_margin_m=0.0), {}),  # no blade: refused
    (0.06, dict(rows=60, rng=12, noise_rel=0.08), {}),
]


def _random_cases(n: int = 30, seed: int = 2024) -> None:
    rng = np.random.default_rng(seed)
    for _ in range(n):
        px = float(rng.choice([0.05, 0.05, 0.1]))
        render = dict(rows=int(rng.choice([40, 60, 90])),
                      noise_rel=float(rng.choice([0.0, 0.01, 0.04])),
                      bit_depth=int(rng.choice([8, 16])), blur_px=float(rng.uniform(0.5, 2.0)),
                      supersample=int(rng.choice([1, 2])),
                      front_sag_m=float(rng.choice([0.0, 0.0, 0.3e-3])),
                      blade_side=str(rng.choice(["left", "right"])),
                      rng=int(rng.integers(1 << 30)), px_mm=px)
        CASES.append((float(rng.uniform(0.02, 0.08)), render, dict(px_mm=px)))


def results() -> list:
    """Every case's result (plain Python values) or its refusal."""
    out: list = []
    for L, render, over in CASES:
        sf = render_stopped_front(L, **render)
        kw = {"px_mm": 0.05, "tb": 310e-6, "b_mm": 1.0, **over}
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", DeprecationWarning)
                r = measure_unbonded(sf.image, **kw)
        except InputError as exc:
            out.append(("error", str(exc), exc.field))
            continue
        d = r.as_dict()
        d["lines_df"] = r.lines.to_dict("list")
        d["extrema"] = {k: v.tolist() for k, v in r.extrema.items()}
        d["scale"] = r.__dict__.get("m_per_px", r.__dict__.get("px_m"))
        d["tb"], d["wl"] = r.tb, r.wavelength
        out.append(d)
    return out


if __name__ == "__main__":
    _random_cases()
    t0 = time.process_time()
    res = results()
    print(f"cases {len(res)}, refused {sum(isinstance(r, tuple) for r in res)}, "
          f"CPU {time.process_time() - t0:.2f} s")
    print("digest", hashlib.sha256(repr(res).encode()).hexdigest())
    if len(sys.argv) > 1:
        with open(sys.argv[1], "w") as f:
            f.write(repr(res))
