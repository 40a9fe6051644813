"""Writing outputs safely: temp name then rename, never over an input."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path

import pandas as pd

from bondlab.errors import InputError

__all__ = ["atomic_write", "ensure_out_dir", "write_table"]


def ensure_out_dir(out: str | Path, inputs: tuple[str | Path, ...] = ()) -> Path:
    """Create the output folder; refuse one that is an input or holds an input file."""
    out = Path(out).resolve()
    for item in inputs:
        p = Path(item).resolve()
        if p == out or (p.is_dir() and out == p):
            raise InputError("--out", "DIR", "a folder that is not an input", str(out))
    if out.exists() and not out.is_dir():
        raise InputError("--out", "DIR", "a folder (a file of that name exists)", str(out))
    out.mkdir(parents=True, exist_ok=True)
    return out


def atomic_write(path: str | Path, writer: Callable[[Path], None]) -> Path:
    """Call ``writer(tmp_path)`` then rename the temp file onto ``path``."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=path.parent)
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
    return path


def write_table(df: pd.DataFrame, out_dir: Path, stem: str) -> list[Path]:
    """Write ``stem.csv`` and ``stem.parquet`` atomically; returns both paths."""
    csv = atomic_write(out_dir / f"{stem}.csv", lambda p: df.to_csv(p, index=False))
    pq = atomic_write(out_dir / f"{stem}.parquet", lambda p: df.to_parquet(p, index=False))
    return [csv, pq]
