"""Chronograph of a bonding front (thesis Fig. III.5) and x(t), v(t) plots per line.

:func:`plot_chronograph` draws the front at every time over the first frame, coloured by
time (the whole contour when it was tracked, else the points on the measuring lines);
:func:`plot_velocity` plots the front position against the timestamps with the steady fit
of every line, and the local velocity (sliding linear fits over the fitted points) against
time; the points the steady fit left out are drawn hollow and get no local velocity.
Both take ``ax=`` (the caller's axes: one for the chronograph, a pair for x(t) and v(t))
and return the Figure they drew on, or the written path when ``path`` is given.
Matplotlib is imported on first use; a new figure is a plain ``Figure`` (no pyplot state,
no backend chosen).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from bondlab.steady import local_velocity

__all__ = ["plot_chronograph", "plot_velocity"]


def _done(fig, own: bool, path):
    """Lay out a figure made here; the figure, or the PNG written (atomically) to ``path``.

    The caller's figure is neither laid out nor closed: saving it leaves it as it was.
    """
    from bondlab._figures import write_png

    if own:
        fig.tight_layout()
    return fig if path is None else write_png(fig, path)


def plot_chronograph(track, path: str | Path | None = None, *, max_fronts: int = 60,
                     ax=None):
    """The front at every time drawn over the first frame (thesis Fig. III.5).

    Parameters
    ----------
    track : FrontTrack
        From :func:`bondlab.vision.track.track_fronts` (with ``contour=True`` for whole
        fronts).
    path : str or Path, optional
        PNG to write (atomically).
    max_fronts : int, optional
        At most this many fronts drawn (evenly spread in time).
    ax : Axes, optional
        Axes to draw into (a new figure when omitted); the time colour bar takes its room
        from them.

    Returns
    -------
    Figure or Path
        The figure drawn on (the one ``ax`` belongs to), or the written path when ``path``
        is given.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from bondlab.io import open_sequence
    >>> from bondlab.synth import WaveSpec, render_sequence
    >>> from bondlab.vision.track import track_fronts
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> _ = render_sequence(WaveSpec(shape=(64, 200), n_frames=6, supersample=1), d / "s")
    >>> tr = track_fronts(open_sequence(d / "s", px_per_mm=10.0), contour=True)
    >>> plot_chronograph(tr, d / "chrono.png").name
    'chrono.png'
    """
    import matplotlib as mpl

    from bondlab._figures import axes_or_new

    img = np.asarray(track.reference_frame, dtype=np.float64)
    rows, cols = img.shape
    px_x, px_y = track.px_per_m
    extent = (-0.5 / px_x * 1e3, (cols - 0.5) / px_x * 1e3,
              (rows - 0.5) / px_y * 1e3, -0.5 / px_y * 1e3)
    own = ax is None
    fig, ax = axes_or_new(ax, figsize=(8, max(2.5, 8 * rows / cols + 1)))
    lo, hi = np.percentile(img, (1, 99.5))
    ax.imshow(img, cmap="gray", extent=extent, vmin=lo, vmax=hi if hi > lo else lo + 1,
              aspect="equal")
    times = np.asarray(track.times_s, dtype=np.float64)
    t_span = max(float(times[-1] - times[0]), 1e-12) if times.size else 1.0
    cmap = mpl.colormaps["viridis"]
    frames = list(track.frame_numbers)
    step = max(1, int(np.ceil(len(frames) / max_fronts)))
    chosen = set(frames[::step])
    if track.contours is not None and len(track.contours):
        for frame, grp in track.contours.groupby("frame"):
            if frame not in chosen:
                continue
            colour = cmap((float(grp["t_s"].iloc[0]) - times[0]) / t_span)
            ax.plot(grp["x_m"] * 1e3, grp["y_m"] * 1e3, color=colour, lw=0.8)
    fronts = track.fronts[track.fronts["frame"].isin(chosen)]
    ax.scatter(fronts["x_m"] * 1e3, fronts["y_m"] * 1e3, c=(fronts["t_s"] - times[0]),
               cmap=cmap, vmin=0.0, vmax=t_span, s=8, marker="o", edgecolors="none")
    for y_m in track.lines["y_m"]:
        ax.axhline(y_m * 1e3, color="w", lw=0.4, ls=":")
    mappable = mpl.cm.ScalarMappable(cmap=cmap, norm=mpl.colors.Normalize(0.0, t_span))
    fig.colorbar(mappable, ax=ax, label="t (s)", shrink=0.8)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title("bonding front chronograph")
    return _done(fig, own, path)


def plot_velocity(track, velocity, path: str | Path | None = None, *, ax=None):
    """Front position x(t) with the steady fits, and local velocity v(t), per line.

    Parameters
    ----------
    track : FrontTrack
    velocity : VelocityResult
        From :func:`bondlab.vision.track.front_velocity`.
    path : str or Path, optional
        PNG to write (atomically).
    ax : pair of Axes, optional
        Axes for x(t) and for v(t) (a new two-panel figure when omitted).

    Returns
    -------
    Figure or Path
        The figure drawn on, or the written path when ``path`` is given.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from bondlab.io import open_sequence
    >>> from bondlab.synth import WaveSpec, render_sequence
    >>> from bondlab.vision.track import front_velocity, track_fronts
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> _ = render_sequence(WaveSpec(shape=(64, 200), n_frames=10, supersample=1), d / "s")
    >>> tr = track_fronts(open_sequence(d / "s", px_per_mm=10.0))
    >>> plot_velocity(tr, front_velocity(tr), d / "v.png").name
    'v.png'
    """
    from bondlab._figures import axes_or_new

    own = ax is None
    fig, (ax1, ax2) = axes_or_new(ax, figsize=(11, 4), ncols=2)
    by_line = {ln.line: ln for ln in velocity.lines}
    for line, grp in track.fronts.groupby("line"):
        grp = grp[np.isfinite(grp["x_m"])].sort_values("t_s")
        res = by_line.get(line)
        label = f"line {line}"
        if res is not None:
            label += f" ({res.status})"
        t = grp["t_s"].to_numpy(float)
        x = grp["x_m"].to_numpy(float)
        fitted = np.ones(t.size, bool)
        if res is not None and res.frames_fitted:  # the steady fit's own points
            fitted = np.isin(grp["frame"].to_numpy(), res.frames_fitted)
        (handle,) = ax1.plot(t[fitted], x[fitted] * 1e3, "o", ms=3, label=label)
        if (~fitted).any():
            ax1.scatter(t[~fitted], x[~fitted] * 1e3, s=12, facecolors="none",
                        edgecolors=handle.get_color(),
                        label="_" if ax1.collections else "hollow: not in the fit")
        if res is not None and res.velocity_m_s is not None:
            sel = (t >= res.t_start_s) & (t <= res.t_end_s) & fitted
            if sel.sum() >= 2:
                intercept = float(np.mean(x[sel] - res.velocity_m_s * t[sel]))
                tt = np.array([res.t_start_s, res.t_end_s])
                ax1.plot(tt, (intercept + res.velocity_m_s * tt) * 1e3, "-",
                         color=handle.get_color(), lw=1)
        if fitted.sum() >= 3:
            v_loc = local_velocity(t[fitted], x[fitted], span=5)
            ax2.plot(t[fitted], v_loc * 1e3, "-", color=handle.get_color(), lw=1, label=label)
    if velocity.velocity_m_s is not None:
        ax2.axhline(velocity.velocity_m_s * 1e3, color="k", ls="--", lw=1,
                    label=f"steady {velocity.velocity_m_s * 1e3:.3g} mm/s")
    ax1.set_xlabel("t (s)")
    ax1.set_ylabel("front position x (mm)")
    ax1.set_title(f"front position ({velocity.status})")
    ax2.set_xlabel("t (s)")
    ax2.set_ylabel("local velocity (mm/s)")
    ax2.set_title("front velocity")
    if ax1.lines:
        ax1.legend(fontsize=7)
    if ax2.lines:
        ax2.legend(fontsize=7)
    return _done(fig, own, path)
