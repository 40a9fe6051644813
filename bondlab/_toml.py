"""Reading TOML inputs (scenes, masks, experiments) with one-line errors."""

from __future__ import annotations

import tomllib
from pathlib import Path

from bondlab.errors import InputError

__all__ = ["read_toml"]


def read_toml(path: str | Path, missing: str) -> dict:
    """Parse a TOML file opened read-only.

    Parameters
    ----------
    path : str or Path
    missing : str
        What was expected when the file does not exist (the error's "expected" part).

    Raises
    ------
    InputError
        ``<path>: file: expected <missing>`` or ``<path>: syntax: expected valid TOML (...)``.
    """
    src = str(path)
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise InputError(src, "file", missing) from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(src, "syntax", f"valid TOML ({exc})") from None
