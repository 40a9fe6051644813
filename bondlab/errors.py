"""Typed errors shared by every bondlab stage.

Bad input and numerical failure are different things and are reported differently:

* :class:`InputError` — the user gave something bondlab cannot use. The message is one
  line naming the source (file or option), the field, and what was expected. The CLI turns
  it into that one line on stderr and exit code 2.
* :class:`SolverError` — a model did not converge, produced a negative gap, or otherwise
  failed numerically. It carries a ``diagnostics`` dict so the failure can be inspected;
  it is never turned into a result.
* :class:`Terminated` — SIGTERM or SIGHUP arrived while bondlab was writing outputs
  (:func:`bondlab._files.signals_raise`); like ``KeyboardInterrupt`` it is not an
  ``Exception``, so only cleanup code sees it. The CLI exits 128 + the signal number.
* :class:`BatchInterrupted` — a batch stopped on Ctrl-C after writing the tables of the
  experiments that finished; it says how to resume. The CLI exits 130.
"""

from __future__ import annotations

__all__ = ["BatchInterrupted", "BondlabError", "InputError", "SolverError", "Terminated"]


class BondlabError(Exception):
    """Base class of every error bondlab raises on purpose."""


class InputError(BondlabError, ValueError):
    """A bad input: names the source, the field and what was expected.

    Parameters
    ----------
    source : str
        File path or option name the bad value came from (``"scene.toml"``, ``"--tb"``).
    field : str
        The key, column, line or parameter that is wrong.
    expected : str
        What would have been accepted.
    got : object, optional
        The offending value, shown in the message when given.
    """

    def __init__(self, source: str, field: str, expected: str, got: object = None):
        self.source = str(source)
        self.field = str(field)
        self.expected = str(expected)
        self.got = got
        msg = f"{self.source}: {self.field}: expected {self.expected}"
        if got is not None:
            msg += f", got {got!r}"
        super().__init__(msg)


class SolverError(BondlabError, RuntimeError):
    """A numerical failure of a model (no convergence, negative gap, step too small).

    Parameters
    ----------
    message : str
        What failed.
    diagnostics : dict, optional
        Solver state at failure: time, step size, Newton counts, residual norms.
    """

    def __init__(self, message: str, diagnostics: dict | None = None):
        self.diagnostics = dict(diagnostics or {})
        super().__init__(message)


class Terminated(BaseException):
    """SIGTERM/SIGHUP turned into an exception so that outputs are cleaned up.

    Parameters
    ----------
    signum : int
        The signal number; the process should exit with ``128 + signum``.
    """

    def __init__(self, signum: int):
        self.signum = int(signum)
        super().__init__(f"terminated by signal {self.signum}")


class BatchInterrupted(BondlabError):
    """A batch stopped by Ctrl-C (SIGINT) once the finished experiments were saved.

    Parameters
    ----------
    result : object
        The :class:`bondlab.batch.BatchResult` of what finished (tables written).
    message : str
        One line: what finished.
    hint : str
        How to resume, appended to the message.
    """

    def __init__(self, result, message: str,
                 hint: str = "run the same batch again to resume"):
        self.result = result
        self.message = message
        self.hint = hint
        super().__init__(f"{message}; {hint}")
