"""The ``bondlab`` command line (Typer).

Every command takes ``--json`` (one JSON object on stdout, SI units, unit-suffixed keys)
and, where it writes files, ``--out DIR``. Bad input is one line on stderr and exit code 2;
a numerical failure of a model is one line on stderr and exit code 3.
"""

from __future__ import annotations

from pathlib import Path

import typer

from bondlab.cli._app import JsonOpt, app, command, emit, renamed_option
from bondlab.cli.campaign import batch, compare_cmd, demo
from bondlab.cli.dcb import energy, lc
from bondlab.cli.scene import laws, simulate
from bondlab.cli.tracking import info, track

__all__ = ["app", "command", "emit", "main"]

# ---------------------------------------------------------------------------------------
# Every command, in the order of ``bondlab --help``; each is a thin layer (parse options,
# call one library function, emit()) in the module named beside it.
# ---------------------------------------------------------------------------------------

app.command()(laws)                 # scene.py
app.command()(simulate)             # scene.py
app.command("track")(track)         # tracking.py
app.command("energy")(energy)       # dcb.py
app.command()(info)                 # tracking.py
app.command("lc")(lc)               # dcb.py
app.command("batch")(batch)         # campaign.py
app.command("compare")(compare_cmd)  # campaign.py
app.command("demo")(demo)           # campaign.py


# The design command's work is in bondlab/design/command.py.
@app.command("design")
@command(flags={"dynamic": "--dynamic", "Ea": "--ea", "bow": "--bow", "waviness": "--waviness",
                "cells_per_zone": "--cells"})
def design(
    target: str = typer.Argument(..., help="Scene or mask TOML file, or a bundled name."),
    bow: float = typer.Option(None, "--bow", help="Bow height b, m (eq. II.17)."),
    waviness: str = typer.Option(None, "--waviness", help='Sinusoid "A,N": m, half periods '
                                 "(eq. II.18)."),
    Ea: float = typer.Option(None, "--ea", help="Adhesion energy Ea, J/m² (default: "
                             "scene's)."),
    margin: str = typer.Option(None, "--margin", help="Bisect a margin: bow, Ea or depth "
                              "(how much more bow, less Ea, shallower cavities)."),
    out: Path = typer.Option(None, "--out", help="Write design.png and the tables (CSV, "
                             "Parquet) here."),
    as_json: bool = JsonOpt,
    screen_only: bool = typer.Option(False, "--screen-only", help="Skip the simulation."),
    dynamic: str = typer.Option("auto", help="Simulation model: auto (fidelity), 1d, 2d."),
    cells: float = typer.Option(3.0, help="Cells per adhesive zone in the simulation."),
    Ea_old: float = typer.Option(None, "--Ea", hidden=True, help="Deprecated spelling of "
                                 "--ea."),
):
    """Will this pattern bond? Static screen (Eac = Ea·wc/w against El, IV.15, IV.16), then
    one simulation for the times and velocities."""
    from bondlab.design.command import design as design_screen

    Ea, _ = renamed_option("--ea", Ea, "--Ea", Ea_old, "Ea")

    emit(design_screen(target, bow, waviness, Ea, margin, as_json, out, None, screen_only=
                       screen_only, dynamic=dynamic, cells_per_zone=cells), as_json)


# -- commands end --


def main() -> None:
    """Console-script entry point."""
    app(prog_name="bondlab")

