"""The ``bondlab`` command line (Typer).

Every command takes ``--json`` (one JSON object on stdout, SI units, unit-suffixed keys)
and, where it writes files, ``--out DIR``. Bad input is one line on stderr and exit code 2;
a numerical failure of a model is one line on stderr and exit code 3.
"""

from __future__ import annotations

import functools
import json
import math
import sys
from pathlib import Path

import numpy as np
import typer

from bondlab.errors import InputError, SolverError

app = typer.Typer(
    no_args_is_help=True,
    add_completion=False,
    help="bondlab: bonding-wave velocity, adhesion energy and the bonding-wave simulator.",
)


@app.callback()
def _root() -> None:
    """bondlab: bonding-wave velocity, adhesion energy and the bonding-wave simulator."""


def _jsonable(obj):
    """Convert numpy scalars/arrays and paths so ``json.dumps`` accepts them; refuse NaN."""
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return _jsonable(obj.item())
    if isinstance(obj, Path):
        return str(obj)
    if isinstance(obj, float) and math.isnan(obj):
        raise ValueError("NaN in a result: refusing to print it")
    return obj


def emit(result: dict, as_json: bool) -> None:
    """Print a result: one JSON object (``--json``) or ``key: value`` lines."""
    clean = _jsonable(result)
    if as_json:
        typer.echo(json.dumps(clean, allow_nan=True))
        return
    for key, value in clean.items():
        if isinstance(value, (list, dict)):
            value = json.dumps(value)
        typer.echo(f"{key}: {value}")


def command(func):
    """Wrap a command: InputError → one line + exit 2, SolverError → one line + exit 3."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except InputError as exc:
            typer.echo(f"error: {exc}", err=True)
            raise typer.Exit(code=2) from None
        except SolverError as exc:
            typer.echo(f"solver error: {exc}", err=True)
            raise typer.Exit(code=3) from None

    return wrapper


# ---------------------------------------------------------------------------------------
# Commands. Each one is a thin layer: parse options, call one library function, emit().
# ---------------------------------------------------------------------------------------

SceneArg = typer.Argument(..., help="Scene TOML file, or a bundled scene name (thesis_beam).")
SetOpt = typer.Option(None, "--set", help="Override a scene key: section.key=value (repeatable).")
JsonOpt = typer.Option(False, "--json", help="Print one JSON object (SI units).")


@app.command()
@command
def laws(
    scene: str = SceneArg,
    set_: list[str] = SetOpt,
    as_json: bool = JsonOpt,
):
    """Closed-form predictions for a scene (IV.1, IV.2, IV.6, IV.9, II.12, IV.16)."""
    from bondlab.laws import scene_laws
    from bondlab.params import load_scene

    emit(scene_laws(load_scene(scene, set_ or ())), as_json)


# -- commands end --


def main() -> None:
    """Console-script entry point."""
    app(prog_name="bondlab")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
