"""Writing outputs safely: temp name then rename, never over an input, nothing left behind.

* :func:`atomic_write` is the one writer of every output file: it writes to a temp name in
  the target folder, gives the file ordinary permissions (``0666 & ~umask``: 0644 under
  the usual umask, where ``mkstemp`` would leave 0600) and renames it; an exception or a
  SIGTERM/SIGHUP during the write removes the temp file.
* :func:`ensure_out_dir` creates an ``--out`` folder and checks that it can be written
  (one :class:`~bondlab.errors.InputError` line otherwise: a path under ``/proc``, an
  immutable or read-only folder).
* :func:`output_session` records what a command creates and writes; when the command
  fails, the files it wrote and the folders it created are removed again.
* :func:`json_ready` / :func:`json_text`: the one JSON serialiser (strict JSON: a
  non-finite number is written as ``null``, never ``NaN`` or ``Infinity``).
"""

from __future__ import annotations

import contextlib
import contextvars
import json
import math
import os
import signal
import tempfile
import threading
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from bondlab.errors import InputError, Terminated

__all__ = ["atomic_write", "ensure_out_dir", "json_ready", "json_text", "output_session",
           "signals_raise", "write_table"]


# -- what a command wrote ----------------------------------------------------------------


@dataclass
class _Outputs:
    """Folders created and files written while an :func:`output_session` is open."""

    keep_written: bool
    created: list[Path] = field(default_factory=list)
    written: list[Path] = field(default_factory=list)

    def discard(self) -> None:
        """Remove the files written (unless kept) and the created folders left empty."""
        if not self.keep_written:
            for path in reversed(self.written):
                with contextlib.suppress(OSError):
                    path.unlink(missing_ok=True)
        for folder in reversed(self.created):
            with contextlib.suppress(OSError):
                folder.rmdir()  # only when empty


_SESSION: contextvars.ContextVar[_Outputs | None] = contextvars.ContextVar(
    "bondlab_outputs", default=None)


@contextlib.contextmanager
def output_session(keep_written: bool = False) -> Iterator[_Outputs]:
    """Record the outputs of one command; on any failure, remove them again.

    Parameters
    ----------
    keep_written : bool
        Keep the files written when the command fails (a batch's per-experiment results
        are what a resumed batch starts from); created folders that are left empty are
        removed either way.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "new"
    >>> try:
    ...     with output_session():
    ...         _ = atomic_write(ensure_out_dir(out) / "a.txt", lambda p: p.write_text("x"))
    ...         raise RuntimeError("the command failed")
    ... except RuntimeError:
    ...     pass
    >>> out.exists()
    False
    """
    record = _Outputs(keep_written)
    token = _SESSION.set(record)
    try:
        yield record
    except BaseException:
        record.discard()
        raise
    finally:
        _SESSION.reset(token)


# -- signals -------------------------------------------------------------------------------

_RAISING_SIGNALS = tuple(getattr(signal, name) for name in ("SIGTERM", "SIGHUP")
                         if hasattr(signal, name))


def _raise_terminated(signum, _frame):
    raise Terminated(signum)


@contextlib.contextmanager
def signals_raise() -> Iterator[None]:
    """Turn SIGTERM and SIGHUP into a :class:`~bondlab.errors.Terminated` exception.

    Their default action kills the process at once, leaving temp files and half-written
    folders; as an exception, ``finally`` blocks and :func:`output_session` clean up.
    Only signals still at their default action are changed, only in the main thread,
    and the previous handlers are restored on exit.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {}
    for sig in _RAISING_SIGNALS:
        if signal.getsignal(sig) is signal.SIG_DFL:
            previous[sig] = signal.signal(sig, _raise_terminated)
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


# -- folders and files ---------------------------------------------------------------------


def _missing_folders(path: Path) -> list[Path]:
    """``path`` and its ancestors that do not exist yet, outermost first."""
    missing = []
    for p in (path, *path.parents):
        if p.exists():
            break
        missing.append(p)
    return missing[::-1]


def ensure_out_dir(out: str | Path, inputs: tuple[str | Path, ...] = (),
                   option: str = "--out") -> Path:
    """Create the output folder and check that files can be written in it.

    Parameters
    ----------
    out : str or Path
        The folder (created with its parents).
    inputs : tuple of paths
        The command's inputs: the folder must not be one of them.
    option : str
        The option or argument that named the folder, for the error message.

    Returns
    -------
    Path
        The resolved folder.

    Raises
    ------
    InputError
        An input, a file, a folder that cannot be created or one that cannot be written.
    """
    out = Path(out).resolve()
    for item in inputs:
        if Path(item).resolve() == out:
            raise InputError(option, "DIR", "a folder that is not an input", str(out))
    if out.exists() and not out.is_dir():
        raise InputError(option, "DIR", "a folder (a file of that name exists)", str(out))
    created = _missing_folders(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        _remove_empty(created)
        raise InputError(option, "DIR", "a folder that can be created",
                         f"{out} ({exc.strerror or exc})") from None
    try:  # an immutable, read-only or full folder: refuse it before any work is done
        fd, probe = tempfile.mkstemp(prefix=".bondlab-probe-", dir=out)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        _remove_empty(created)
        raise InputError(option, "DIR", "a folder where files can be written",
                         f"{out} ({exc.strerror or exc})") from None
    session = _SESSION.get()
    if session is not None:
        session.created.extend(created)
    return out


def _remove_empty(folders: list[Path]) -> None:
    for folder in reversed(folders):
        with contextlib.suppress(OSError):
            folder.rmdir()


def atomic_write(path: str | Path, writer: Callable[[Path], object]) -> Path:
    """Call ``writer(tmp_path)``, give the file ordinary permissions, rename it to ``path``.

    Parameters
    ----------
    path : str or Path
        Final file name (its folder must exist).
    writer : callable
        Writes the content to the path it is given (its return value is ignored).

    Returns
    -------
    Path

    Raises
    ------
    InputError
        The folder cannot be written (the message names the file).
    """
    path = Path(path)
    with signals_raise():
        try:
            fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix,
                                       dir=path.parent)
        except OSError as exc:
            raise InputError(str(path), "file", "a writable output folder",
                             exc.strerror or str(exc)) from None
        os.close(fd)
        try:
            writer(Path(tmp))
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; outputs are ordinary files
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
    session = _SESSION.get()
    if session is not None:
        session.written.append(path)
    return path


def write_table(df: pd.DataFrame, out_dir: Path, stem: str) -> list[Path]:
    """Write ``stem.csv`` and ``stem.parquet`` atomically; returns both paths."""
    csv = atomic_write(out_dir / f"{stem}.csv", lambda p: df.to_csv(p, index=False))
    pq = atomic_write(out_dir / f"{stem}.parquet", lambda p: df.to_parquet(p, index=False))
    return [csv, pq]


# -- strict JSON -----------------------------------------------------------------------------


def json_ready(obj):
    """Convert a result to plain JSON types, strictly.

    numpy scalars and arrays become Python numbers and lists, paths strings, tuples lists.
    A non-finite float (NaN, ±inf) becomes ``None`` (JSON ``null``): "no finite value",
    for example ``w_over_d`` of an infinitely wide plate (docs/formats.md, "JSON output").

    Examples
    --------
    >>> json_ready({"w_over_d": float("inf"), "v": np.float64(0.5), "n": [np.int64(2)]})
    {'w_over_d': None, 'v': 0.5, 'n': [2]}
    """
    if isinstance(obj, dict):
        return {str(k): json_ready(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_ready(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return json_ready(obj.tolist())
    if isinstance(obj, np.generic):
        return json_ready(obj.item())
    if isinstance(obj, Path):
        return str(obj)
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if obj is pd.NA or obj is pd.NaT:
        return None
    return obj


def json_text(obj, indent: int | None = None) -> str:
    """:func:`json_ready` then ``json.dumps(..., allow_nan=False)``: always strict JSON.

    Examples
    --------
    >>> json_text({"width_m": float("inf")})
    '{"width_m": null}'
    """
    return json.dumps(json_ready(obj), allow_nan=False, indent=indent)
