"""Fit declared free parameters of the model to a set of measured velocities.

The example is the thesis's: the 2D law (IV.6) fits the measured v(w) and v(Ea) only with
**Ea + 24 mJ/m²** (docs/physics.md §4) — an offset specific to one setup, a fitted parameter of
the comparison. :func:`calibrate` minimises the weighted residuals
``r_i = (v_model,i(θ) − v_i) / u_i`` with :func:`scipy.optimize.least_squares` and returns
the parameters with their standard uncertainties from the fit covariance
``(Jᵀ J)⁻¹`` (``absolute_sigma=True``: the ``u_i`` are standard uncertainties; otherwise the
covariance is scaled by the reduced χ²), and the residual of every experiment.

Examples
--------
>>> from bondlab.laws import velocity_2d
>>> from bondlab.params import Scene, scene_key
>>> scenes = [Scene().with_overrides([f"plate.width={w}"]) for w in (0.01, 0.02, 0.04)]
>>> v = [float(velocity_2d(0.064, 50e-9, 1.85e-5, s.plate.D, s.plate.width)) for s in scenes]
>>> obs = [Measurement(f"w{i}", s, vi, 0.03 * vi) for i, (s, vi) in enumerate(zip(scenes, v))]
>>> fit = calibrate(obs, [FreeParameter("adhesion.Ea", "offset")])
>>> round(fit.values["adhesion.Ea_offset"] * 1e3, 2)
24.0
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd
from scipy.optimize import least_squares

from bondlab._validate import finite_number
from bondlab.compare.fidelity import choose_model
from bondlab.errors import InputError
from bondlab.params import Scene, scene_key
from bondlab.sim.models import predict

__all__ = ["CalibrationResult", "FreeParameter", "Measurement", "calibrate"]

_KINDS = ("offset", "value", "scale")


@dataclass(frozen=True)
class FreeParameter:
    """A scene key the comparison may adjust.

    Parameters
    ----------
    key : str
        ``section.key`` of the scene (``adhesion.Ea``).
    kind : {"offset", "value", "scale"}
        ``offset``: key + θ (θ in the key's unit); ``value``: key = θ; ``scale``: key · θ.
    initial : float, optional
        Starting value (default 0 for an offset, 1 for a scale, required for a value).
    bounds : (float, float)
        Bounds on θ.
    """

    key: str
    kind: str = "offset"
    initial: float | None = None
    bounds: tuple[float, float] = (-math.inf, math.inf)

    source: str = field(default="free", compare=False)

    def __post_init__(self):
        scene_key(self.key, self.source, "free.key")
        if self.kind not in _KINDS:
            raise InputError(self.source, f"free {self.key}: kind", "offset, value or scale",
                             self.kind)
        if self.kind == "value" and self.initial is None:
            raise InputError(self.source, f"free {self.key}: initial",
                             "a starting value for kind value")
        for name, value in (("initial", self.initial), *zip(("bounds[0]", "bounds[1]"),
                                                             self.bounds, strict=True)):
            if value is not None and (isinstance(value, bool) or math.isnan(value)):
                raise InputError(self.source, f"free {self.key}: {name}", "a number", value)
        if not self.bounds[0] < self.bounds[1]:
            raise InputError(self.source, f"free {self.key}: bounds", "[low, high], low < high",
                             list(self.bounds))

    @property
    def name(self) -> str:
        """Column name of the parameter: ``<key>_<kind>``."""
        return f"{self.key}_{self.kind}"

    @property
    def start(self) -> float:
        """Starting value of θ."""
        if self.initial is not None:
            return float(self.initial)
        return 1.0 if self.kind == "scale" else 0.0

    def apply(self, scene: Scene, theta: float) -> Scene:
        """The scene with θ applied.

        Examples
        --------
        >>> FreeParameter("adhesion.Ea").apply(Scene(), 0.024).adhesion.Ea
        0.064
        """
        section, name = self.key.split(".")
        current = getattr(getattr(scene, section), name)
        new = {"offset": current + theta, "value": theta, "scale": current * theta}[self.kind]
        return scene.with_overrides([f"{self.key}={float(new)!r}"])


@dataclass(frozen=True)
class Measurement:
    """One measured velocity with the scene it was measured on.

    Attributes
    ----------
    experiment : str
        Identifier (sample, cycle or group).
    scene : Scene
        Nominal scene (width, measured Ea, ...).
    velocity_m_s, velocity_u_m_s : float
        Measured velocity and its standard uncertainty.
    """

    experiment: str
    scene: Scene
    velocity_m_s: float
    velocity_u_m_s: float

    def __post_init__(self):
        for name in ("velocity_m_s", "velocity_u_m_s"):
            finite_number(getattr(self, name), self.experiment, name, positive=True)


@dataclass
class CalibrationResult:
    """Fitted free parameters, their uncertainties and the residuals.

    Attributes
    ----------
    values, uncertainties : dict
        θ and its standard uncertainty per :attr:`FreeParameter.name`.
    covariance : ndarray
        Covariance of θ (order of ``parameters``).
    parameters : list of FreeParameter
    residuals : DataFrame
        One row per measurement: ``experiment``, ``model``, ``velocity_m_s``,
        ``velocity_u_m_s``, ``velocity_nominal_m_s`` (model at the starting θ),
        ``velocity_fit_m_s``, ``residual_m_s`` (measured − fitted), ``residual_norm``
        (residual / u).
    chi2, dof, chi2_red : float, int, float
    success : bool
        False when the optimiser failed, or when a parameter is not identifiable (the
        model does not depend on it): its uncertainty is then NaN, never 0.
    message : str
    metadata : dict
        Every setting used.
    """

    values: dict
    uncertainties: dict
    covariance: np.ndarray
    parameters: list
    residuals: pd.DataFrame
    chi2: float
    dof: int
    chi2_red: float
    success: bool
    message: str
    metadata: dict = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return {
            "values": self.values, "uncertainties": self.uncertainties,
            "covariance": self.covariance.tolist(), "chi2": self.chi2, "dof": self.dof,
            "chi2_red": self.chi2_red, "success": self.success, "message": self.message,
            "residuals": self.residuals.to_dict("records"), "metadata": self.metadata,
        }


def _velocity(scene: Scene, model: str, options: dict) -> float:
    pred = predict(scene, model, **({} if model == "law" else options))
    return 0.0 if pred.velocity_m_s is None else float(pred.velocity_m_s)


def calibrate(measurements, free, *, model: str = "auto", absolute_sigma: bool = True,
              options: dict | None = None, diff_step: float | None = None
              ) -> CalibrationResult:
    """Fit free parameters so the model matches measured velocities.

    Parameters
    ----------
    measurements : sequence of Measurement
    free : sequence of FreeParameter
        The declared free parameters (at least one, fewer than the measurements).
    model : str
        ``"auto"`` (model chosen once per measurement on its nominal scene by
        :func:`~bondlab.compare.fidelity.choose_model`) or a model name.
    absolute_sigma : bool
        Take the uncertainties as absolute (covariance (JᵀJ)⁻¹) or scale the covariance by
        the reduced χ².
    options : dict, optional
        Simulator options (``resolution=``...).
    diff_step : float, optional
        Finite-difference step of the Jacobian, relative to each parameter's natural size
        (its start, or a tenth of the key's value for an offset): default 1e-6 when every
        model is the law, 1e-2 when a simulator is involved (its answer carries a
        discretisation error that a tiny step would differentiate).

    Returns
    -------
    CalibrationResult
    """
    measurements, free = list(measurements), list(free)
    options = dict(options or {})
    if not free:
        raise InputError("compare", "free", "at least one free parameter")
    if len(measurements) <= len(free):
        raise InputError("compare", "experiments",
                         f"more measurements than free parameters ({len(free)})",
                         len(measurements))
    models = [choose_model(m.scene, model).model for m in measurements]
    v = np.array([m.velocity_m_s for m in measurements])
    u = np.array([m.velocity_u_m_s for m in measurements])

    def predicted(theta) -> np.ndarray:
        out = np.empty(len(measurements))
        for i, (m, mod) in enumerate(zip(measurements, models, strict=True)):
            scene = m.scene
            for p, t in zip(free, theta, strict=True):
                scene = p.apply(scene, float(t))
            out[i] = _velocity(scene, mod, options)
        return out

    # The optimiser works on x = θ / scale (scale: the parameter's natural size, a tenth
    # of the key's value for an offset), so that the finite-difference step diff_step is
    # relative to that size even where θ starts at 0.
    scale = _natural_scale(free, measurements)

    def residual(x) -> np.ndarray:
        try:
            return (predicted(x * scale) - v) / u
        except InputError:  # θ made the scene invalid (e.g. Ea < 0): steer away
            return np.full(v.size, 1e6)

    theta0 = np.array([p.start for p in free])
    lo, hi = (np.array([p.bounds[k] for p in free]) / scale for k in (0, 1))
    if diff_step is None:
        diff_step = 1e-6 if set(models) == {"law"} else 1e-2
    res = least_squares(residual, theta0 / scale, bounds=(lo, hi), method="trf",
                        diff_step=diff_step)
    theta = res.x * scale
    J = res.jac / scale  # ∂r/∂θ
    chi2 = float(np.sum(res.fun**2))
    dof = v.size - theta0.size
    chi2_red = chi2 / dof
    cov, sig, why = _uncertainties(J, chi2_red, free, absolute_sigma)
    success, message = (bool(res.success), str(res.message)) if why is None else (False, why)
    v_fit = predicted(theta)
    table = pd.DataFrame({
        "experiment": [m.experiment for m in measurements], "model": models,
        "velocity_m_s": v, "velocity_u_m_s": u, "velocity_nominal_m_s": predicted(theta0),
        "velocity_fit_m_s": v_fit, "residual_m_s": v - v_fit, "residual_norm": (v - v_fit) / u,
    })
    return CalibrationResult(
        values={p.name: float(t) for p, t in zip(free, theta, strict=True)},
        uncertainties={p.name: float(s) for p, s in zip(free, sig, strict=True)},
        covariance=cov, parameters=free, residuals=table, chi2=chi2, dof=dof,
        chi2_red=chi2_red, success=success, message=message,
        metadata={"model": model, "absolute_sigma": absolute_sigma, "nfev": int(res.nfev),
                  "options": repr(sorted(options.items())), "diff_step": diff_step,
                  "free": [_free_record(p) for p in free]},
    )


def _free_record(p: FreeParameter) -> dict:
    """A free parameter as plain JSON (infinite bounds: null)."""
    return {"key": p.key, "kind": p.kind, "initial": p.start,
            "bounds": [b if math.isfinite(b) else None for b in p.bounds]}


def _natural_scale(free: list[FreeParameter], measurements: list[Measurement]) -> np.ndarray:
    """Each parameter's natural size: its start, or a tenth of the key's value (offsets)."""
    return np.array([max(abs(p.start), 0.1 * max(abs(_base_value(m.scene, p))
                                                 for m in measurements), 1e-12)
                     for p in free])


def _uncertainties(J: np.ndarray, chi2_red: float, free: list[FreeParameter],
                   absolute_sigma: bool) -> tuple[np.ndarray, np.ndarray, str | None]:
    """Covariance (JᵀJ)⁻¹ (× χ²_red unless ``absolute_sigma``) and 1σ of the fitted θ.

    A parameter the model velocity does not depend on (or only through another one) has
    no defined uncertainty: then NaN and the reason (the fit is not a result; never u = 0).
    """
    cov = np.linalg.pinv(J.T @ J)
    if not absolute_sigma:
        cov = cov * chi2_red
    sig = np.sqrt(np.abs(np.diag(cov)))
    flat = [p.key for p, col in zip(free, J.T, strict=True)
            if not (np.all(np.isfinite(col)) and np.any(col != 0))]
    if flat or np.linalg.matrix_rank(J) < len(free) or not np.all(np.isfinite(sig) & (sig > 0)):
        which = ", ".join(flat) if flat else ", ".join(p.key for p in free)
        return (np.full((len(free), len(free)), math.nan), np.full(len(free), math.nan),
                f"not identifiable: the model velocity does not depend on {which} "
                "(or not independently) at the fitted values; uncertainty undefined")
    return cov, sig, None


def _base_value(scene: Scene, p: FreeParameter) -> float:
    section, name = p.key.split(".")
    return float(getattr(getattr(scene, section), name))
