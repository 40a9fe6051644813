"""Shared input checks: each raises :class:`~bondlab.errors.InputError` (source, field,
expected) so that every bad value is reported as one line (docs/design.md, "errors").

The library names the *field* (``"tb"``, ``"workers"``); the CLI names the flag it came from.

Examples
--------
>>> finite_number(0.5, "scene.toml", "plate.E", positive=True)
0.5
>>> finite_number(True, "experiment.toml", "fps")
Traceback (most recent call last):
...
bondlab.errors.InputError: experiment.toml: fps: expected a finite number, got True
>>> one_of("x", "--kind", "kind", ("Ea", "Ec"))
Traceback (most recent call last):
...
bondlab.errors.InputError: --kind: kind: expected one of Ea, Ec, got 'x'
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from bondlab.errors import InputError

__all__ = ["ARGUMENT", "Key", "finite_number", "flag_error", "in_range", "is_number", "one_of",
           "positive_int", "read_keys"]


#: The source of an error in a keyword argument of a library function: the error names the
#: argument as its field, and the CLI turns it into the option's flag (:func:`flag_error`).
ARGUMENT = "argument"


def flag_error(exc: InputError, flags: dict[str, str]) -> InputError:
    """The CLI's view of a library argument error: its source becomes the option's flag.

    Examples
    --------
    >>> str(flag_error(InputError(ARGUMENT, "workers", "an integer >= 1", 0),
    ...                {"workers": "--workers"}))
    '--workers: workers: expected an integer >= 1, got 0'
    """
    if exc.source != ARGUMENT or exc.field not in flags:
        return exc
    return InputError(flags[exc.field], exc.field, exc.expected, exc.got)


def is_number(value: Any) -> bool:
    """True for a real number (numpy scalars included; not a bool, not a string)."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def finite_number(value: Any, source: str, field: str, *, positive: bool = False,
                  non_negative: bool = False, expected: str | None = None,
                  coerce: bool = False) -> float:
    """``value`` as a finite float, optionally > 0 (``positive``) or >= 0 (``non_negative``).

    Parameters
    ----------
    value : object
        What the user gave (a TOML value, a keyword argument).
    source, field : str
        Where it came from, for the error line.
    positive, non_negative : bool
        The sign the value must have.
    expected : str, optional
        The "expected ..." text of the error line (default: from the sign).
    coerce : bool
        Take whatever ``float()`` reads (``"0.5"``, ``True``) instead of refusing
        non-numbers; the error line still shows the value as given.

    Returns
    -------
    float

    Raises
    ------
    InputError
        Not a number (bools are refused), not finite, or of the wrong sign.
    """
    if expected is None:
        expected = ("a finite number > 0" if positive else
                    "a finite number >= 0" if non_negative else "a finite number")
    number = value
    if coerce:
        try:
            number = float(value)
        except (TypeError, ValueError):
            number = math.nan
    if not is_number(number) or not math.isfinite(number):
        raise InputError(source, field, expected, value)
    if (positive and number <= 0) or (non_negative and number < 0):
        raise InputError(source, field, expected, value)
    return float(number)


def in_range(value: Any, source: str, field: str, low: float, high: float, *,
             closed: bool = True) -> float:
    """``value`` as a float in ``[low, high]`` (``closed``) or ``(low, high)``.

    Raises
    ------
    InputError
        Not a finite number, or outside the interval.
    """
    interval = f"[{low:g}, {high:g}]" if closed else f"({low:g}, {high:g})"
    expected = f"a number in {interval}"
    if not is_number(value) or not math.isfinite(value):
        raise InputError(source, field, expected, value)
    inside = low <= value <= high if closed else low < value < high
    if not inside:
        raise InputError(source, field, expected, value)
    return float(value)


def positive_int(value: Any, source: str, field: str, minimum: int = 1) -> int:
    """``value`` as an int >= ``minimum`` (bools and floats refused).

    Raises
    ------
    InputError
        Not an integer, or below ``minimum``.
    """
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise InputError(source, field, f"an integer >= {minimum}", value)
    return value


def one_of(value: Any, source: str, field: str, choices: Iterable[Any]) -> Any:
    """``value`` if it is one of ``choices``.

    Raises
    ------
    InputError
        Naming every accepted choice.
    """
    choices = tuple(choices)
    if value not in choices:
        raise InputError(source, field, "one of " + ", ".join(map(str, choices)), value)
    return value


# -- declarative tables -----------------------------------------------------------------------


#: The kinds of value a :class:`Key` accepts, with the default "expected" text.
_KIND_EXPECTED = {
    "any": "a value",
    "number": "a finite number",
    "positive": "a finite number > 0",
    "int": "an integer >= {minimum}",
    "str": "a non-empty string",
    "choice": "one of {choices}",
    "table": "a table [{name}]",
    "str_list": "a list of strings",
    "tables": "an array of tables [[{name}]]",
}


@dataclass(frozen=True)
class Key:
    """One key of a TOML table: its kind, default and what the error line says.

    Parameters
    ----------
    name : str
        The key.
    kind : {"any", "number", "positive", "int", "str", "choice", "table", "str_list", "tables"}
        What the value must be ("any": checked by the caller; "tables": a TOML array of
        tables, each checked by the caller).
    default : object
        Used when the key is absent (None: absent stays None).
    required : bool
        Absent is an error.
    expected : str, optional
        The "expected ..." text of the error line (default: from ``kind``).
    minimum : int
        Smallest accepted value of an ``int``.
    choices : tuple
        Accepted values of a ``choice``.
    """

    name: str
    kind: str
    default: Any = None
    required: bool = False
    expected: str | None = None
    minimum: int = 0
    choices: tuple = ()

    def describe(self) -> str:
        """The "expected ..." text of this key's error line."""
        if self.expected is not None:
            return self.expected
        return _KIND_EXPECTED[self.kind].format(
            minimum=self.minimum, name=self.name, choices=", ".join(map(str, self.choices)))

    def check(self, value: Any, source: str, field: str) -> Any:
        """``value`` converted (floats) if it is of this key's kind, else InputError."""
        ok = {
            "any": lambda v: True,
            "number": lambda v: is_number(v) and math.isfinite(v),
            "positive": lambda v: is_number(v) and math.isfinite(v) and v > 0,
            "int": lambda v: (isinstance(v, int) and not isinstance(v, bool)
                              and v >= self.minimum),
            "str": lambda v: isinstance(v, str) and v != "",
            "choice": lambda v: v in self.choices,
            "table": lambda v: isinstance(v, dict),
            "str_list": lambda v: isinstance(v, list) and all(isinstance(s, str) for s in v),
            "tables": lambda v: isinstance(v, list),
        }[self.kind](value)
        if not ok:
            raise InputError(source, field, self.describe(), value)
        return float(value) if self.kind in ("number", "positive") else value


def read_keys(table: dict, keys: Sequence[Key], source: str, prefix: str = "", *,
              strict: bool = True) -> dict:
    """Check a TOML table against its declared keys; the values (or defaults) by name.

    Parameters
    ----------
    table : dict
        The parsed table.
    keys : sequence of Key
        Its schema, in the order the keys are checked.
    source : str
        The file, for the error line.
    prefix : str
        Prepended to the field names (``"calibration."``: ``calibration.px_mm``).
    strict : bool
        Refuse keys that are not declared.

    Returns
    -------
    dict
        One entry per declared key.

    Raises
    ------
    InputError
        The first unknown key (``strict``), missing required key or wrong value.

    Examples
    --------
    >>> read_keys({"lines": 2}, [Key("lines", "int", 3, minimum=1), Key("w_m", "positive")],
    ...           "experiment.toml")
    {'lines': 2, 'w_m': None}
    """
    names = [k.name for k in keys]
    if strict:
        for name in table:
            if name not in names:
                raise InputError(source, prefix + name,
                                 "one of " + ", ".join(sorted(names)) + " (unknown key)")
    out = {}
    for key in keys:
        field = prefix + key.name
        if key.name not in table:
            if key.required:
                raise InputError(source, field, key.describe())
            out[key.name] = key.default
            continue
        out[key.name] = key.check(table[key.name], source, field)
    return out
