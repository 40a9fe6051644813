"""plot_energy_series draws without pyplot, into the caller's axes when given."""

import numpy as np
from matplotlib.figure import Figure

from bondlab.energy import adhesion_energy, energy_series, plot_energy_series


def test_energy_series_goes_on_the_given_axes():
    t, L = np.array([60.0, 600.0, 6000.0]), np.array([0.072, 0.068, 0.064])
    series = energy_series(t, L, 310e-6)
    fig = Figure()
    ax = fig.subplots()
    assert plot_energy_series(series, ax=ax, label="Ea") is ax
    (line,) = ax.lines
    assert np.array_equal(line.get_xdata(), t)
    expected = [adhesion_energy(Li, 310e-6) * 1e3 for Li in L]           # mJ/m², eq. I.3
    assert np.allclose(line.get_ydata(), expected, rtol=1e-12, atol=0)
    assert ax.get_xscale() == "log" and ax.get_legend() is not None


def test_a_new_energy_figure_is_pyplot_free():
    ax = plot_energy_series(energy_series([1.0, 10.0], [0.07, 0.06], 310e-6))
    assert type(ax.figure) is Figure
    assert ax.figure.canvas.manager is None                 # pyplot did not make or keep it
