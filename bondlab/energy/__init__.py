"""bondlab.energy: DCB (blade) adhesion energies and their uncertainty budgets.

See :mod:`bondlab.energy.dcb` (the DCB model: beam formulas in ``beams``, orthotropic
silicon and the crack-length correction in ``materials``, fringe offset ``a`` and
``L = Lc + a + b`` in ``profile``, one measurement in ``measurement``) and
:mod:`bondlab.energy.budget` (linear worst case, GUM root-sum-square, Monte Carlo, for the
symmetric pair, two wafers or a rigid one).
"""

from bondlab.energy.budget import BUDGET_METHODS, BudgetResult, energy_budget
from bondlab.energy.dcb import (
    MATERIALS,
    SI_C11,
    SI_C12,
    SI_C44,
    EnergyResult,
    Material,
    OrthotropicConstants,
    adhesion_energy,
    apparent_energy,
    crack_length_correction,
    dcb_energy,
    energy_from_fringes,
    energy_series,
    fringe_offset,
    get_material,
    opening_profile,
    orthotropic_constants,
    plot_energy_series,
    unbonded_length,
)

__all__ = [
    "BUDGET_METHODS",
    "MATERIALS",
    "SI_C11",
    "SI_C12",
    "SI_C44",
    "BudgetResult",
    "EnergyResult",
    "Material",
    "OrthotropicConstants",
    "adhesion_energy",
    "apparent_energy",
    "crack_length_correction",
    "dcb_energy",
    "energy_budget",
    "energy_from_fringes",
    "energy_series",
    "fringe_offset",
    "get_material",
    "opening_profile",
    "orthotropic_constants",
    "plot_energy_series",
    "unbonded_length",
]
