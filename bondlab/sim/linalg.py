"""Linear solves of the Newton systems: banded LU (1D) and sparse LU (2D)."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.linalg import solve_banded
from scipy.sparse.linalg import splu

from bondlab.errors import SolverError

__all__ = ["BAND", "SparseNewton", "banded_solve", "row_scaled_splu"]

#: Band half-width of the 1D Jacobian with the unknowns interleaved (u, w, v per node).
BAND = 5


def banded_solve(J: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Solve ``A x = rhs`` with ``A`` in row-band form ``J[k, off + BAND] = A[k, k + off]``.

    Rows are equilibrated (scaled to unit max) first: the Reynolds rows carry the air
    mobility g³, which spans ten decades between the bonded zone and the open gap.
    """
    n = J.shape[0]
    scale = np.max(np.abs(J), axis=1)
    if not np.all(scale > 0):
        raise SolverError("singular Jacobian: an empty row", {"row": int(np.argmin(scale))})
    Js = J / scale[:, None]
    ab = np.zeros((2 * BAND + 1, n))
    for off in range(-BAND, BAND + 1):
        col = off + BAND
        if off >= 0:
            ab[BAND - off, off:] = Js[: n - off, col]
        else:
            ab[BAND - off, : n + off] = Js[-off:, col]
    return solve_banded((BAND, BAND), ab, rhs / scale, overwrite_ab=True, overwrite_b=True,
                        check_finite=False)


def row_scaled_splu(J: sp.spmatrix):
    """Sparse LU of the row-equilibrated Jacobian (the 2D Newton systems).

    Rows are scaled to unit max for the reason given in :func:`banded_solve`.

    Returns
    -------
    lu : scipy.sparse.linalg.SuperLU
        Factors of ``diag(row_scale) @ J``; solve ``J x = b`` as ``lu.solve(b * row_scale)``.
    row_scale : ndarray

    Raises
    ------
    SolverError
        An empty row, or a factorisation that fails (a singular Jacobian).
    """
    rs = np.asarray(abs(J).max(axis=1).todense()).ravel()
    if not np.all(rs > 0):
        raise SolverError("singular Jacobian: an empty row", {})
    row_scale = 1.0 / rs
    try:
        lu = splu((sp.diags(row_scale) @ J).tocsc(), permc_spec="COLAMD")
    except RuntimeError as exc:
        raise SolverError(f"sparse LU failed: {exc}", {"unknowns": int(J.shape[0])}) from None
    return lu, row_scale


class SparseNewton:
    """The Newton update of a 2D problem: ``−J⁻¹F`` with the row-scaled sparse LU of
    :func:`row_scaled_splu`, factorised on the first iteration of a step and reused after.

    The class using it provides ``jacobian(y, c_udot)`` and sets ``_lu = None`` and
    ``factorizations = 0``.
    """

    _lu: object
    _row_scale: np.ndarray
    factorizations: int

    def newton_update(self, y: np.ndarray, c_udot: float, F: np.ndarray,
                      first: bool = True) -> np.ndarray:
        """−J⁻¹F; the factorisation is reused after the first iteration."""
        if first or self._lu is None:
            self._lu, self._row_scale = row_scaled_splu(self.jacobian(y, c_udot))  # type: ignore[attr-defined]
            self.factorizations += 1
        return self._lu.solve(-F * self._row_scale)  # type: ignore[attr-defined]
