"""Deprecated module paths kept for one release (docs/design.md, "where things are").

A shim module calls :func:`moved_module` and assigns the result to its ``__getattr__``: the
old path then resolves every public name of the new module, with a
:class:`DeprecationWarning` at the first use of each name, and nothing is warned at import
(``pytest --doctest-modules`` imports every module of the package).
"""

from __future__ import annotations

import importlib
import warnings
from collections.abc import Callable
from typing import Any


def moved_module(old: str, new: str) -> Callable[[str], Any]:
    """A module ``__getattr__`` forwarding the public names of ``new`` under ``old``.

    Parameters
    ----------
    old, new : str
        Dotted module paths: the deprecated one and the one the code moved to.

    Returns
    -------
    callable
        ``__getattr__(name)``: the attribute of ``new``, after a DeprecationWarning;
        AttributeError for private and dunder names and for names ``new`` does not export.
    """

    def __getattr__(name: str) -> Any:
        target = importlib.import_module(new)
        if name.startswith("_") or name not in getattr(target, "__all__", ()):
            raise AttributeError(f"module {old!r} has no attribute {name!r}")
        warnings.warn(f"{old} is deprecated and will be removed in the next release; "
                      f"import {name} from {new}", DeprecationWarning, stacklevel=2)
        return getattr(target, name)

    return __getattr__
