"""bondlab.synth: synthetic IR pictures and sequences with known ground truth."""

from bondlab.synth.disk import render_disk
from bondlab.synth.render import (
    finesse_coefficient,
    quantize,
    render_gap_image,
    transmission,
)

__all__ = [
    "finesse_coefficient",
    "quantize",
    "render_disk",
    "render_gap_image",
    "transmission",
]
