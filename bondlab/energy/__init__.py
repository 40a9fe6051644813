"""bondlab.energy: DCB (blade) adhesion energies and their uncertainty budgets.

See :mod:`bondlab.energy.dcb` (beam formulas, orthotropic silicon, crack-length
correction, fringe offset ``a``, ``L = Lc + a + b``) and :mod:`bondlab.energy.budget`
(linear worst case, GUM root-sum-square, Monte Carlo).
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
