"""The travelling wave of two free plates: the gap of the pair as one plate on a flat bottom.

On a bottom wafer free to bend (``[substrate] deformable = true``, ``support = "free"``)
and flat, both plates obey linear Kirchhoff equations with the same forces on the gap,
opposite in sign (docs/physics.md §3, :class:`bondlab.sim.pair.BondingPair1D`)::

    D   ∇⁴u_top = F(g) − q,        D_b ∇⁴u_b = −F(g) − q_b,

F the air pressure and the adhesion (functions of the gap g = u_top − u_b only), q = ρ g tw
and q_b = ρ g t_b their weights. Subtracting, the gap obeys one plate equation,

    D_eff ∇⁴g = F(g) − q_eff,   D_eff = D D_b/(D + D_b),   q_eff = D_eff (q/D − q_b/D_b),

with the free edges' conditions (homogeneous, the same ν) carried over. Far from the start
edge, where a steady front exists, the free pair's travelling wave is therefore the
single-plate wave (:func:`bondlab.sim.wave.travelling_wave`) of a plate of rigidity D_eff
under the weight q_eff on a rigid flat bottom: :func:`equivalent_plate`. Two identical
wafers have D_eff = D/2 and no net weight on the gap (both fall together). A bottom wafer
thinner than the top one sags more than it under its weight and pulls the gap open
ahead (q_eff < 0), which the wave's window (cut ahead of a front the weight closes) does
not model: refused. Clamped supports fix the pair's geometry, so no steady state exists
there (time stepping only).
"""

from __future__ import annotations

import dataclasses

from bondlab.errors import InputError
from bondlab.params import Scene

__all__ = ["equivalent_plate", "is_free_pair"]


def is_free_pair(scene: Scene) -> bool:
    """True for a flat deformable bottom wafer free to bend (the wave's two-plate case)."""
    sub = scene.substrate
    return sub.deformable and sub.support == "free" and sub.shape == "flat"


def equivalent_plate(scene: Scene) -> Scene:
    """The scene with its free pair reduced to one plate on a rigid flat bottom.

    Parameters
    ----------
    scene : Scene
        A scene with ``substrate.deformable = true``.

    Returns
    -------
    Scene
        ``plate.E`` scaled to D_eff = D D_b/(D + D_b), ``gravity.g`` to the net weight
        q_eff = D_eff (q/D − q_b/D_b) on the plate's thickness, ``substrate`` rigid (module
        docstring).

    Raises
    ------
    InputError
        A clamped or spacer support, a shaped natural shape (no steady state), or a bottom
        wafer thinner than the top one with gravity (q_eff < 0).
    """
    sub, pl = scene.substrate, scene.plate
    if not is_free_pair(scene):
        raise InputError(scene.source, "substrate.support", '"free" on a flat bottom wafer '
                         "for the travelling wave of two plates (clamped supports and "
                         "shaped wafers have no steady state: model 1d or 2d)",
                         f"{sub.support}, {sub.shape}")
    D_b = sub.E / (1.0 - pl.nu**2) * sub.thickness**3 / 12.0
    D_eff = pl.D * D_b / (pl.D + D_b)
    # q_eff / (ρ tw) with q = ρ g tw, q_b = ρ g t_b (the bottom wafer has the plate's ρ)
    g_eff = scene.gravity.g * D_eff * (1.0 / pl.D - sub.thickness / (pl.thickness * D_b))
    if g_eff < -1e-12 * abs(scene.gravity.g):
        raise InputError(scene.source, "substrate.thickness", ">= plate.thickness for the "
                         "travelling wave of two plates with gravity (a thinner bottom wafer "
                         "sags more and pulls the gap open: model 1d or 2d)", sub.thickness)
    return dataclasses.replace(
        scene, plate=dataclasses.replace(pl, E=pl.E * D_eff / pl.D),
        gravity=dataclasses.replace(scene.gravity, g=max(g_eff, 0.0)),
        substrate=dataclasses.replace(sub, deformable=False, support="clamped"))
