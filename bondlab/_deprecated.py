"""Deprecated module paths and keyword arguments kept for one release (docs/design.md,
"where things are").

A shim module calls :func:`moved_module` and assigns the result to its ``__getattr__``: the
old path then resolves every public name of the new module, with a
:class:`DeprecationWarning` at the first use of each name, and nothing is warned at import
(``pytest --doctest-modules`` imports every module of the package). A function whose
keyword was renamed takes both and resolves them with :func:`renamed_keyword`.
"""

from __future__ import annotations

import importlib
import warnings
from collections.abc import Callable
from typing import Any

from bondlab._validate import ARGUMENT
from bondlab.errors import InputError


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


def renamed_keyword(new: str, value: Any, old: str, old_value: Any, *, unit: str = "",
                    stacklevel: int = 3) -> tuple[Any, str]:
    """The value of a keyword argument renamed in this release, and the name it came under.

    Parameters
    ----------
    new, old : str
        The keyword's name and its deprecated alias.
    value, old_value : object
        What the caller passed under each (None: not passed).
    unit : str
        What the warning says about the new keyword's unit where it differs from the old
        one's (``"in metres"``): the caller converts the old value itself.
    stacklevel : int
        Of the warning; 3 names the line that called the function calling this.

    Returns
    -------
    (object, str)
        The value as given and the name it was given under (``new`` where neither was
        given: ``(None, new)``).

    Raises
    ------
    InputError
        Both names given (source ``"argument"``, field ``new``).

    Examples
    --------
    >>> renamed_keyword("b", 1e-3, "b_mm", None)
    (0.001, 'b')
    >>> renamed_keyword("b", 1e-3, "b_mm", 1.0)
    Traceback (most recent call last):
    ...
    bondlab.errors.InputError: argument: b: expected b= or its deprecated alias b_mm=, not both
    """
    if old_value is None:
        return value, new
    if value is not None:
        raise InputError(ARGUMENT, new, f"{new}= or its deprecated alias {old}=, not both")
    note = f" ({unit})" if unit else ""
    warnings.warn(f"{old}= is deprecated and will be removed in the next release; pass "
                  f"{new}={note} instead", DeprecationWarning, stacklevel=stacklevel)
    return old_value, old
