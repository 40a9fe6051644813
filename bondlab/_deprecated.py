"""Deprecated module paths and keyword arguments kept for one release (docs/design.md,
"where things are").

A shim module calls :func:`moved_module` and assigns the result to its ``__getattr__``: the
old path then resolves every public name of the new module, with a
:class:`DeprecationWarning` at the first use of each name, and nothing is warned at import
(``pytest --doctest-modules`` imports every module of the package). A renamed keyword
argument goes through :func:`renamed_argument` (same unit) or :func:`renamed_keyword` (the
unit changed too: the caller converts), a renamed dataclass field through
:func:`renamed_fields`.
"""

from __future__ import annotations

import functools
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


def renamed_argument(where: str, old: str, new: str, old_value: Any, new_value: Any, *,
                     stacklevel: int = 3) -> Any:
    """The value of a renamed keyword argument, given under its new or its old name.

    Parameters
    ----------
    where : str
        The function (``"open_sequence"``), for the warning and the error line.
    old, new : str
        The deprecated and the current keyword (same meaning, same unit).
    old_value, new_value : object
        What was passed under each (None: not given).
    stacklevel : int
        Of the warning: 3 names the line that called ``where`` when ``where`` calls this.

    Returns
    -------
    object
        ``new_value``, or ``old_value`` with a :class:`DeprecationWarning` when only the
        old name was given.

    Raises
    ------
    InputError
        Both names given.

    Examples
    --------
    >>> renamed_argument("render_disk", "px_mm_x", "px_per_mm_x", None, 12.0)
    12.0
    """
    if old_value is None:
        return new_value
    if new_value is not None:
        from bondlab._validate import ARGUMENT
        from bondlab.errors import InputError

        raise InputError(ARGUMENT, new, f"{new} or its deprecated spelling {old} ({where}), "
                         "not both", "both")
    warnings.warn(f"{where}({old}=...) is deprecated and will be removed in the next "
                  f"release; use {new}=", DeprecationWarning, stacklevel=stacklevel)
    return old_value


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
        from bondlab._validate import ARGUMENT
        from bondlab.errors import InputError

        raise InputError(ARGUMENT, new, f"{new}= or its deprecated alias {old}=, not both")
    note = f" ({unit})" if unit else ""
    warnings.warn(f"{old}= is deprecated and will be removed in the next release; pass "
                  f"{new}={note} instead", DeprecationWarning, stacklevel=stacklevel)
    return old_value, old


def _alias(new: str) -> property:
    """A read-only property returning the attribute ``new``."""

    def get(self: Any) -> Any:
        return getattr(self, new)
    return property(get, doc=f"Deprecated name of ``{new}``, for one release.")


def renamed_fields(renames: dict[str, str]) -> Callable[[type], type]:
    """Class decorator of a dataclass whose fields were renamed (old name → new name).

    The old names are still accepted as keyword arguments of the constructor (through
    :func:`renamed_argument`: a DeprecationWarning) and read as properties; the fields,
    :func:`dataclasses.replace` and :func:`dataclasses.asdict` know only the new names.

    Examples
    --------
    >>> from dataclasses import dataclass
    >>> @renamed_fields({"px_mm": "px_per_mm"})
    ... @dataclass(frozen=True)
    ... class Spec:
    ...     px_per_mm: float = 10.0
    >>> Spec(px_per_mm=4.0).px_mm
    4.0
    """

    def decorate(cls: type) -> type:
        init = cls.__init__  # type: ignore[misc]

        @functools.wraps(init)
        def __init__(self, *args, **kwargs):
            for old, new in renames.items():
                if kwargs.get(old) is not None:
                    kwargs[new] = renamed_argument(cls.__name__, old, new, kwargs.pop(old),
                                                   kwargs.get(new))
                kwargs.pop(old, None)
            init(self, *args, **kwargs)

        cls.__init__ = __init__  # type: ignore[misc]
        for old, new in renames.items():
            setattr(cls, old, _alias(new))
        return cls

    return decorate
