"""The Typer app of the ``bondlab`` command and what every command shares: one-line errors,
exit codes, :func:`emit` and the common options (the commands: the other modules of
:mod:`bondlab.cli`, registered in ``bondlab/cli/__init__.py``).
"""

from __future__ import annotations

import functools
import sys

import typer
import typer.core

from bondlab._validate import flag_error
from bondlab.errors import BatchInterrupted, InputError, SolverError, Terminated


class _OneLineErrors(typer.core.TyperGroup):
    """Usage errors (a missing option, a value of the wrong type) as one stderr line too.

    Click prints a usage block or a framed panel; bondlab's contract is one line and exit
    code 2 for every bad input.
    """

    def main(self, *args, **kwargs):
        standalone_mode = kwargs.pop("standalone_mode", True)
        try:
            rv = super().main(*args, **{**kwargs, "standalone_mode": False})
        except typer.TyperException as exc:  # Click's usage errors derive from it
            if type(exc).__name__ == "NoArgsIsHelpError":  # bare `bondlab`: the help page
                return super().main(*args, **{**kwargs, "standalone_mode": standalone_mode})
            ctx = getattr(exc, "ctx", None)
            where = ctx.command_path if ctx is not None else "bondlab"
            typer.echo(f"error: {where}: {_one_line(exc.format_message())} "
                       f"(see {where} --help)", err=True)
            rv = exc.exit_code
        except typer.Abort:
            typer.echo("interrupted", err=True)
            rv = 130
        if not standalone_mode:
            return rv
        sys.exit(rv if isinstance(rv, int) else 0)


app = typer.Typer(
    cls=_OneLineErrors,
    no_args_is_help=True,
    add_completion=False,
    help="bondlab: bonding-wave velocity, adhesion energy and the bonding-wave simulator.",
)


@app.callback()
def _root() -> None:
    """bondlab: bonding-wave velocity, adhesion energy and the bonding-wave simulator."""


def emit(result: dict, as_json: bool) -> None:
    """Print a result: one strict JSON object (``--json``) or ``key: value`` lines.

    JSON goes through :func:`bondlab._files.json_text`: a non-finite number is ``null``
    (docs/formats.md, "JSON output"), never ``NaN`` or ``Infinity``. The lines show a
    number as it is (``w_over_d: inf``), lists and tables as that same strict JSON.
    """
    from bondlab._files import json_text

    if as_json:
        typer.echo(json_text(result))
        return
    for key, value in result.items():
        if hasattr(value, "tolist"):  # numpy scalar or array
            value = value.tolist()
        if isinstance(value, (list, tuple, dict)):
            value = json_text(value)
        typer.echo(f"{key}: {value}")


#: Library argument → the option that sets it: an InputError of a library function names
#: the argument (source :data:`bondlab._validate.ARGUMENT`); the CLI reports the flag.
_FLAGS = {
    "workers": "--workers", "scheduler": "--scheduler", "margin": "--margin",
    "idle_s": "--idle", "fps": "--fps", "tb": "--tb", "model": "--model", "kind": "--kind",
    "level": "--level", "draws": "--draws", "levels": "--levels", "every": "--every",
    "question": "--question", "lines": "--lines", "strips": "--strips",
    "blade_side": "--blade-side", "band_px": "--band-px", "Ee_u_rel": "--ee-u-rel",
    "mm_per_px": "--mm-per-px",
}


def renamed_option(new_flag: str, new_value, old_flag: str, old_value, field: str):
    """The value of an option given under its flag or under its deprecated spelling.

    The old spelling (a hidden option, kept for one release) is noted: one warning line on
    stderr when the command ends, or a note at the end of its one error line (the one-line
    contract of a failed command holds). Giving both is an InputError naming both flags.

    Parameters
    ----------
    new_flag, old_flag : str
        The option's flag and its deprecated spelling (``"--mm-per-px"``, ``"--px-mm"``).
    new_value, old_value : object
        What each was given (None: not given).
    field : str
        The library field the value goes to, for the error line.

    Returns
    -------
    (value, flag)
        The value given (None: neither) and the flag it came under, for error lines.
    """
    if old_value is None:
        return new_value, new_flag
    if new_value is not None:
        raise InputError(f"{new_flag}/{old_flag}", field, f"{new_flag} or its deprecated "
                         f"spelling {old_flag}, not both", "both")
    _NOTICES.append(f"{old_flag} is deprecated and will be removed in the next release; "
                    f"use {new_flag}")
    return old_value, old_flag


#: The deprecation notes of the command running (:func:`renamed_option`), said when it ends.
_NOTICES: list[str] = []


def _say(line: str) -> None:
    """The command's last stderr line: ``line`` with the deprecation notes appended."""
    notes = "".join(f" (warning: {n})" for n in _NOTICES)
    _NOTICES.clear()
    typer.echo(line + notes, err=True)


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def command(func=None, *, keep_written: bool = False, flags: dict[str, str] | None = None):
    """Wrap a command: one stderr line and an exit code for every way it can stop.

    InputError → exit 2, SolverError → exit 3, Ctrl-C → exit 130, SIGTERM/SIGHUP →
    128 + the signal. A command that fails leaves no output behind: the files it wrote
    and the folders it created are removed (:func:`bondlab._files.output_session`;
    ``keep_written``: a batch keeps its per-experiment results, they are what a resumed
    batch starts from). ``flags``: this command's own argument → flag names, added to
    :data:`_FLAGS` (a field such as ``b`` is a different option in each command).
    """
    if func is None:
        return functools.partial(command, keep_written=keep_written, flags=flags)
    known = {**_FLAGS, **(flags or {})}
    kept = ("the results saved so far are kept; run the same command again to resume"
            if keep_written else "the outputs of this run were removed")

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        from bondlab._files import output_session, signals_raise

        _NOTICES.clear()
        try:
            with signals_raise(), output_session(keep_written=keep_written):
                result = func(*args, **kwargs)
            for note in _NOTICES:
                typer.echo(f"warning: {note}", err=True)
            _NOTICES.clear()
            return result
        except InputError as exc:
            _say(f"error: {_one_line(flag_error(exc, known))}")
            raise typer.Exit(code=2) from None
        except SolverError as exc:
            _say(f"solver error: {_one_line(exc)}")
            raise typer.Exit(code=3) from None
        except BatchInterrupted as exc:
            _say(f"interrupted: {_one_line(exc)}")
            raise typer.Exit(code=130) from None
        except KeyboardInterrupt:
            _say(f"interrupted: {kept}")
            raise typer.Exit(code=130) from None
        except Terminated as exc:
            _say(f"terminated by signal {exc.signum}: {kept}")
            raise typer.Exit(code=128 + exc.signum) from None

    return wrapper


SceneArg = typer.Argument(..., help="Scene TOML file, or a bundled scene name (thesis_beam).")
SetOpt = typer.Option(None, "--set", help="Override a scene key: section.key=value (repeatable).")
JsonOpt = typer.Option(False, "--json", help="Print one JSON object (SI units).")


def parse_window(text: str):
    if text in ("auto", "thesis"):
        return text
    try:
        t0, t1 = (float(v) for v in text.split(","))
    except ValueError:
        raise InputError("--window", "window", '"auto", "thesis" or "t0,t1" in seconds',
                         text) from None
    return (t0, t1)
