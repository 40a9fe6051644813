"""Results of the bonding-wave models, with their cost and error next to the answer."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import pandas as pd

from bondlab.params import Scene

__all__ = ["RUN_STATUSES", "BladeResult", "SimulationResult"]

#: Statuses of a wave simulation (a run's outcome; a measured velocity's are
#: :data:`bondlab.vision.velocity.STATUSES`). ``STATUSES``, its name before, is kept for
#: one release.
RUN_STATUSES = ("steady", "stopped", "reached_end", "unsteady")


def __getattr__(name: str) -> object:
    if name == "STATUSES":
        import warnings

        warnings.warn("bondlab.sim.result.STATUSES is deprecated and will be removed in the "
                      "next release; use RUN_STATUSES", DeprecationWarning, stacklevel=2)
        return RUN_STATUSES
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


@dataclass
class SimulationResult:
    """A front-propagation run.

    Attributes
    ----------
    scene : Scene
    model : str
        ``"1d"`` (or ``"2d"``, ``"wave"``, ``"law"`` from other models).
    status : str
        ``steady`` (velocity over the steady window), ``stopped`` (front at rest at
        ``stopped_at_m``), ``reached_end`` (front reached the far edge; the velocity is from
        the part before) or ``unsteady`` (no window where the velocity settles).
    velocity_m_s, velocity_u_m_s : float or None
        Steady velocity and its fit uncertainty; None when stopped.
    window_s : tuple
        Fit window (t0, t1).
    front : DataFrame
        ``t_s``, ``x_front_m`` at every accepted step.
    profiles : DataFrame
        Long table ``t_s``, ``x_m``, ``gap_m``, ``pressure_Pa`` at the snapshot times.
    wall_s : float
        Wall time of this run (without the error-estimate companion run).
    error_estimate_rel : float or None
        Richardson estimate of the relative discretisation error of the velocity (from a
        companion run with cells ×2 and step tolerance ×8), or None if not computed.
    diagnostics : dict
        Steps, rejected steps, Newton iterations, grid, tolerances, versions.
    fields : DataFrame or None
        2D: the whole snapshots, long table ``t_s``, ``y_m``, ``x_m``, ``gap_m``,
        ``pressure_Pa`` (``profiles`` holds their centre row); None in 1D.
    energy_audit : dict or None
        1D: the run's energy balance (:class:`bondlab.sim.energy.EnergyAudit`, J per
        metre of width, with ``residual_rel``); None where it is not computed.
    """

    scene: Scene
    model: str
    status: str
    velocity_m_s: float | None
    velocity_u_m_s: float | None
    window_s: tuple[float, float]
    front: pd.DataFrame
    profiles: pd.DataFrame
    wall_s: float
    diagnostics: dict = field(default_factory=dict)
    error_estimate_rel: float | None = None
    stopped_at_m: float | None = None
    velocity_extrapolated_m_s: float | None = None
    lines: pd.DataFrame | None = None
    extra: dict = field(default_factory=dict)
    energy_audit: dict | None = None
    fields: pd.DataFrame | None = None

    def to_dict(self) -> dict:
        """JSON-ready summary (unit-suffixed keys; no arrays but the front table's tail)."""
        out = {
            "scene": self.scene.name,
            "model": self.model,
            "status": self.status,
            "velocity_m_s": self.velocity_m_s,
            "velocity_u_m_s": self.velocity_u_m_s,
            "window_s": list(self.window_s),
            "front_final_m": float(self.front["x_front_m"].iloc[-1]),
            "t_final_s": float(self.front["t_s"].iloc[-1]),
            "wall_s": self.wall_s,
            "error_estimate_rel": self.error_estimate_rel,
            "velocity_extrapolated_m_s": self.velocity_extrapolated_m_s,
            "diagnostics": self.diagnostics,
        }
        if self.stopped_at_m is not None:
            out["stopped_at_m"] = self.stopped_at_m
        if self.energy_audit is not None:
            out["energy_audit"] = self.energy_audit
        out.update(self.extra)
        return {k: (None if isinstance(v, float) and math.isnan(v) else v)
                for k, v in out.items()}

    def to_xarray(self):
        """The fields as an ``xarray.Dataset``: ``gap_m``, ``pressure_Pa`` over
        (``t_s``, ``x_m``), ``x_front_m`` over ``t_front_s``, and in 2D
        ``x_front_lines_m`` over (``t_lines_s``, ``y_m``) and the whole snapshots
        ``gap_xy_m``, ``pressure_xy_Pa`` over (``t_s``, ``y_m``, ``x_m``); units in the attributes
        (:func:`bondlab.io.fields.simulation_dataset`; needs ``bondlab[xarray]``)."""
        from bondlab.io.fields import simulation_dataset

        return simulation_dataset(self)


@dataclass
class BladeResult:
    """Static equilibrium on a blade.

    Attributes
    ----------
    unbonded_length_m : float
        From the clamp point of the fitted cantilever (II.9) to the blade at the far edge.
    front_m : float
        Position of the contact point from the start edge.
    law_L_m : float
        Eq. II.12 for the same scene.
    profile : DataFrame
        ``x_m``, ``gap_m``.
    error_estimate_rel : float or None
        Richardson estimate from a run with cells ×2.
    """

    scene: Scene
    unbonded_length_m: float
    front_m: float
    law_L_m: float
    profile: pd.DataFrame
    wall_s: float
    diagnostics: dict = field(default_factory=dict)
    error_estimate_rel: float | None = None

    def to_dict(self) -> dict:
        out = {
            "scene": self.scene.name,
            "model": "1d" if self.scene.plate.is_1d or "L_front_edge_m" not in
            self.diagnostics else "2d",
            "status": "equilibrium",
            "L_m": self.unbonded_length_m,
            "L_front_m": self.scene.plate.length - self.front_m,
            "front_m": self.front_m,
            "static_L_law_m": self.law_L_m,
            "L_vs_law_rel": self.unbonded_length_m / self.law_L_m - 1.0,
            "wall_s": self.wall_s,
            "error_estimate_rel": self.error_estimate_rel,
            "diagnostics": self.diagnostics,
        }
        for key in ("L_front_center_m", "L_front_edge_m"):
            if key in self.diagnostics:
                out[key] = self.diagnostics[key]
        return out
