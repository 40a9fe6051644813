"""Times and velocities read off a simulated front: what the dynamic tier adds to the record.

The front table (``t_s``, ``x_front_m``: the leading front at every accepted step) of
:class:`bondlab.design.dynamic.DynamicResult` gives the first-passage time t(x) of every
position the front reached (the front's running maximum: a front that recedes a little
does not pass a point twice). From it:

* ``time_to_bond_s``: the time the front reaches the far edge (the run's
  ``reached_end``), null when it stops or is undecided;
* a zone's ``velocity_m_s``: the mean velocity over the part of the zone the front
  crossed, (x_b − x_a) / (t(x_b) − t(x_a)), from where the front entered it (or started)
  to where it left it (or stopped);
* a trench's ``crossing_time_s`` = t(x2) − t(x1), from the near to the far edge, and its
  ``stall_s``: the crossing time less the time the approach velocity (over the last
  :data:`APPROACH_M` before x1) would take to cover the width — the time lost waiting for
  the plate to come back into adhesion range.

Every quantity the front did not reach is null.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

__all__ = ["APPROACH_M", "FrontTimes", "front_times"]

#: Length before a trench over which the approach velocity is measured, m.
APPROACH_M = 2e-3


class FrontTimes:
    """First-passage times of a front table.

    Parameters
    ----------
    front : DataFrame
        ``t_s``, ``x_front_m``.
    """

    def __init__(self, front: pd.DataFrame):
        self.t = front["t_s"].to_numpy(dtype=float)
        self.x = np.maximum.accumulate(front["x_front_m"].to_numpy(dtype=float))
        self.x_start = float(self.x[0])
        self.x_reached = float(self.x[-1])

    def passage(self, x: float) -> float | None:
        """Time the front first reaches ``x``, s (None: never; 0 behind the start)."""
        if x <= self.x_start:
            return 0.0
        if x > self.x_reached:
            return None
        i = int(np.searchsorted(self.x, x, side="left"))  # first sample at or past x
        if i == 0 or self.x[i] == self.x[i - 1]:
            return float(self.t[i])
        f = (x - self.x[i - 1]) / (self.x[i] - self.x[i - 1])
        return float(self.t[i - 1] + f * (self.t[i] - self.t[i - 1]))

    def mean_velocity(self, a: float, b: float) -> float | None:
        """Mean velocity over the reached part of [a, b], m/s (None: under 1 µm of it)."""
        a, b = max(a, self.x_start), min(b, self.x_reached)
        if b - a < 1e-6:
            return None
        ta, tb = self.passage(a), self.passage(b)
        if ta is None or tb is None or tb <= ta:
            return None
        return (b - a) / (tb - ta)


def front_times(front: pd.DataFrame, zones: list[dict], features: list[dict],
                status: str) -> dict:
    """Fill the dynamic fields of the record's zones and features (in place).

    Parameters
    ----------
    front : DataFrame
        The leading front.
    zones, features : list of dict
        The record's ``zones`` (``x0_m``, ``x1_m``) and ``features`` (``x1_m``, ``x2_m``,
        ``width_m``).
    status : str
        The run's ``reached_end``, ``stopped`` or ``t_end``.

    Returns
    -------
    dict
        ``time_to_bond_s`` (reached_end only), ``t_final_s``, ``x_final_m``.
    """
    ft = FrontTimes(front)
    for z in zones:
        z["velocity_m_s"] = ft.mean_velocity(z["x0_m"], z["x1_m"])
        z["reached_dynamic"] = ft.x_reached >= z["x0_m"]
    for f in features:
        t1, t2 = ft.passage(f["x1_m"]), ft.passage(f["x2_m"])
        f["arrival_s"] = t1
        f["crossing_time_s"] = None if t1 is None or t2 is None else t2 - t1
        v = ft.mean_velocity(f["x1_m"] - APPROACH_M, f["x1_m"])
        f["stall_s"] = (None if f["crossing_time_s"] is None or v is None
                        else max(f["crossing_time_s"] - f["width_m"] / v, 0.0))
    t_final = float(ft.t[-1])
    return {"time_to_bond_s": t_final if status == "reached_end" else None,
            "t_final_s": t_final, "x_final_m": ft.x_reached}
