"""The one check of a DCB input: a finite number, positive (or non-negative), in its unit."""

from __future__ import annotations

from bondlab._validate import finite_number


def checked(value, source: str, field: str, unit: str = "m", *, zero: bool = False,
            what: str = "number") -> float:
    """``value`` as a float > 0 (``zero``: >= 0), else an InputError naming ``field``
    (expected "a positive ``what`` in ``unit``").

    Examples
    --------
    >>> checked("0.5", "adhesion_energy", "L")
    0.5
    >>> checked(-1.0, "adhesion_energy", "b", zero=True)
    Traceback (most recent call last):
    ...
    bondlab.errors.InputError: adhesion_energy: b: expected a non-negative number in m, got -1.0
    """
    expected = f"a {'non-negative' if zero else 'positive'} {what} in {unit}"
    return finite_number(value, source, field, positive=not zero, non_negative=zero,
                         expected=expected, coerce=True)
