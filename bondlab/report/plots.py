"""Figures of a campaign against the models (matplotlib, no pyplot): one function per figure.

Every function takes plain tables (the batch's ``samples``/``results``/``budgets``, a
comparison table, a sweep table) and returns a :class:`matplotlib.figure.Figure`; nothing
is read or written here. Every function takes ``ax=`` (the caller's axes; a new figure when
omitted) and returns the Figure it drew on. Velocities are plotted in mm/s, energies in
mJ/m², lengths in mm.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd

from bondlab.laws import reduction_distance, velocity_2d, velocity_2d_dimensionless
from bondlab.params import Scene
from bondlab.report.figures import axes_or_new

__all__ = [
    "plot_budgets",
    "plot_dimensionless",
    "plot_energy_time",
    "plot_velocity_vs_energy",
    "plot_velocity_vs_width",
]


def _wave_samples(samples: pd.DataFrame) -> pd.DataFrame:
    s = samples[(samples["kind"] == "wave") & np.isfinite(samples["velocity_m_s"].astype(float))]
    return s.copy()


def _scene_of(row, base: Scene) -> Scene:
    overrides = json.loads(row["scene_set"]) if isinstance(row["scene_set"], str) else []
    return base.with_overrides(overrides)


def _law_curve(base: Scene, Ea: float, widths) -> np.ndarray:
    a = base.adhesion
    return velocity_2d(Ea, a.z0, base.fluid.eta, base.plate.D, widths)


def _law_legend(ax, offset_J_m2: float) -> None:
    """Legend outside the axes, with one entry per law line style."""
    ax.plot([], [], ":", color="gray", label="2D law (IV.6) at the measured Ea")
    if offset_J_m2:
        ax.plot([], [], "-", color="gray",
                label=f"2D law at Ea + {offset_J_m2 * 1e3:.1f} mJ/m² (fitted)")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))


def _laid_out(fig, own: bool):
    """The Figure, laid out tightly when this module made it (the caller's stays as it is)."""
    if own:
        fig.tight_layout()
    return fig


def _measured_with_law(ax, x, grp, label: str, xx, law, offset_J_m2: float) -> None:
    """Measured velocities against ``x`` (SI) with the law ``law(offset)`` over ``xx``, one colour.

    The law is drawn dotted at the measured Ea (``law(0.0)``) and solid at Ea + offset.
    """
    (h,) = ax.plot([], [])
    color = h.get_color()
    ax.errorbar(x * 1e3, grp["velocity_m_s"] * 1e3, yerr=grp["velocity_u_m_s"] * 1e3,
                fmt="o", color=color, capsize=3, label=label)
    ax.plot(xx * 1e3, law(0.0) * 1e3, ":", color=color, lw=1)
    if offset_J_m2:
        ax.plot(xx * 1e3, law(offset_J_m2) * 1e3, "-", color=color, lw=1.2)


def _finish_law_axes(fig, ax, own: bool, xlabel: str, title: str, offset_J_m2: float):
    """Labels, law legend and grid of a velocity-vs-x figure; its Figure."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel("front velocity (mm/s)")
    ax.set_title(title)
    _law_legend(ax, offset_J_m2)
    ax.grid(alpha=0.3)
    return _laid_out(fig, own)


def plot_velocity_vs_width(samples: pd.DataFrame, base: Scene, *, offset_J_m2: float = 0.0,
                           sweep: pd.DataFrame | None = None, ax=None):
    """Measured v(w) per nominal Ea, with the 2D law (IV.6) at Ea and at Ea + offset.

    Parameters
    ----------
    samples : DataFrame
        Batch samples table.
    base : Scene
        Scene for the law's other parameters (z0, η, D).
    offset_J_m2 : float
        Fitted Ea offset (0: none drawn).
    sweep : DataFrame, optional
        A :func:`bondlab.compare.sweep.sweep` over ``plate.width`` (models' points).
    ax : Axes, optional
        Axes to draw into (a new figure when omitted).

    Returns
    -------
    Figure
        One colour per nominal Ea: the measured points and that energy's law lines; the
        sweep's points as hollow squares.
    """
    own = ax is None
    fig, ax = axes_or_new(ax, figsize=(8.4, 4.2))
    s = _wave_samples(samples)
    for Ea, grp in s.groupby("Ea_scene_J_m2"):
        w = grp["width_m"].to_numpy(float)
        ww = np.linspace(0.6 * w.min(), 1.3 * w.max(), 100)
        _measured_with_law(ax, w, grp, f"measured, Ea = {Ea * 1e3:.0f} mJ/m²", ww,
                           lambda off, Ea=Ea, ww=ww: _law_curve(base, Ea + off, ww), offset_J_m2)
    if sweep is not None and len(sweep):
        for model, grp in sweep.groupby("model"):
            w = grp["value"].to_numpy(float)
            finite = np.isfinite(w)
            if finite.any():
                ax.plot(w[finite] * 1e3, grp["velocity_m_s"][finite] * 1e3, "s", mfc="none",
                        ms=7, label=f"model {model} (sweep)")
            if (~finite).any():
                ax.axhline(float(grp["velocity_m_s"][~finite].iloc[0]) * 1e3, ls="--", lw=0.8,
                           color="gray", label=f"model {model}, w = ∞")
    return _finish_law_axes(fig, ax, own, "beam width w (mm)", "velocity vs width", offset_J_m2)


def plot_velocity_vs_energy(samples: pd.DataFrame, base: Scene, *, offset_J_m2: float = 0.0,
                            ax=None):
    """Measured v(Ea) per width, with the 2D law at Ea and at Ea + offset.

    Parameters
    ----------
    samples, base, offset_J_m2
        As for :func:`plot_velocity_vs_width`; widths with a single Ea are left out.
    ax : Axes, optional
        Axes to draw into (a new figure when omitted).

    Returns
    -------
    Figure
        One colour per beam width: the measured points and that width's law lines.
    """
    own = ax is None
    fig, ax = axes_or_new(ax, figsize=(8.4, 4.2))
    s = _wave_samples(samples)
    for w, grp in s.groupby("width_m"):
        if grp["Ea_scene_J_m2"].nunique() < 2:
            continue
        Ea = grp["Ea_scene_J_m2"].to_numpy(float)
        ee = np.linspace(0.7 * Ea.min(), 1.3 * Ea.max(), 100)
        _measured_with_law(ax, Ea, grp, f"measured, w = {w * 1e3:.0f} mm", ee,
                           lambda off, w=w, ee=ee: _law_curve(base, ee + off, w), offset_J_m2)
    return _finish_law_axes(fig, ax, own, "measured Ea (mJ/m²)", "velocity vs adhesion energy",
                            offset_J_m2)


def plot_dimensionless(samples: pd.DataFrame, base: Scene, *, offset_J_m2: float = 0.0,
                       ax=None):
    """v/v0 against w/d (IV.9, IV.10), with Ea + offset in v0 and d.

    Parameters
    ----------
    samples, base, offset_J_m2
        As for :func:`plot_velocity_vs_width`; every sample's own scene (its
        ``scene_set`` over ``base``) gives its d and v0.
    ax : Axes, optional
        Axes to draw into (a new figure when omitted).

    Returns
    -------
    Figure
        All samples on one master curve 1 + d/w + (d/w)² when the law holds.
    """
    from bondlab.laws import velocity_2d_v0

    own = ax is None
    fig, ax = axes_or_new(ax, figsize=(6.4, 4.2))
    s = _wave_samples(samples)
    xs, ys, us = [], [], []
    for _, row in s.iterrows():
        scene = _scene_of(row, base)
        a, p = scene.adhesion, scene.plate
        Ea = a.Ea + offset_J_m2
        d = float(reduction_distance(Ea, a.z0, p.D))
        v0 = float(velocity_2d_v0(Ea, a.z0, scene.fluid.eta, p.D))
        xs.append(p.width / d)
        ys.append(row["velocity_m_s"] / v0)
        us.append(row["velocity_u_m_s"] / v0)
    if xs:
        ax.errorbar(xs, ys, yerr=us, fmt="o", capsize=3, label="measured")
        r = np.linspace(0.7 * min(xs), 1.3 * max(xs), 100)
        ax.plot(r, velocity_2d_dimensionless(r), "-", label="1 + d/w + (d/w)² (IV.10)")
    ax.set_xlabel("w / d")
    ax.set_ylabel("v / v0")
    ax.set_title(f"dimensionless law (Ea + {offset_J_m2 * 1e3:.1f} mJ/m²)")
    if xs:
        ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _laid_out(fig, own)


def plot_budgets(budgets: pd.DataFrame, ax=None):
    """Energy budgets: relative contribution of every input, per blade experiment.

    Parameters
    ----------
    budgets : DataFrame
        The batch's budgets table (``experiment``, ``input``, ``contribution_rel``).
    ax : Axes, optional
        Axes to draw into (a new figure when omitted).

    Returns
    -------
    Figure
        One group of bars per input, one bar per experiment (in %).
    """
    own = ax is None
    fig, ax = axes_or_new(ax, figsize=(6.4, 3.6))
    if len(budgets):
        exps = list(dict.fromkeys(budgets["experiment"]))
        inputs = list(dict.fromkeys(budgets["input"]))
        width = 0.8 / max(1, len(exps))
        for k, exp in enumerate(exps):
            grp = budgets[budgets["experiment"] == exp].set_index("input")
            vals = [float(grp["contribution_rel"].get(i, math.nan)) * 100 for i in inputs]
            ax.bar(np.arange(len(inputs)) + k * width, np.nan_to_num(vals), width,
                   label=str(exp))
        ax.set_xticks(np.arange(len(inputs)) + 0.4 - width / 2, inputs)
        ax.legend(fontsize=7)
    ax.set_ylabel("contribution to u(E)/E (%)")
    ax.set_title("energy budgets")
    ax.grid(alpha=0.3, axis="y")
    return _laid_out(fig, own)


def plot_energy_time(series: pd.DataFrame, ax=None):
    """L(t) and Ea(t) of the blade experiments (the S-curve in log t).

    Parameters
    ----------
    series : DataFrame
        ``t_s``, ``L_m``, ``energy_J_m2`` and optionally ``energy_u_J_m2``.
    ax : pair of Axes, optional
        Axes for L(t) and Ea(t) (a new two-panel figure when omitted).

    Returns
    -------
    Figure
    """
    from bondlab.energy import plot_energy_series

    own = ax is None
    fig, (ax1, ax2) = axes_or_new(ax, figsize=(10, 3.8), ncols=2)
    if len(series):
        ax1.plot(series["t_s"], series["L_m"] * 1e3, "o-")
        ax1.set_xscale("log")
        plot_energy_series(series, ax=ax2, label="from L (I.3)")
        if "energy_u_J_m2" in series:
            ax2.errorbar(series["t_s"], series["energy_J_m2"] * 1e3,
                         yerr=series["energy_u_J_m2"] * 1e3, fmt="none", capsize=3)
    ax1.set_xlabel("time since bonding (s)")
    ax1.set_ylabel("unbonded length L (mm)")
    ax1.set_title("L(t)")
    ax1.grid(alpha=0.3)
    ax2.set_title("Ea(t)")
    return _laid_out(fig, own)
