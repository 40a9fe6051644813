"""bondlab.synth: synthetic IR pictures and sequences with known ground truth."""

from bondlab.synth.disk import render_disk
from bondlab.synth.render import (
    finesse_coefficient,
    quantize,
    render_gap_image,
    transmission,
)
from bondlab.synth.scene import (
    WaveSpec,
    front_positions_m,
    gap_field,
    gap_profile,
    render_wave_frame,
    truth_lines_px,
)
from bondlab.synth.sequence import (
    MemorySequence,
    choose_dropped_frames,
    render_frames,
    render_sequence,
)

__all__ = [
    "MemorySequence",
    "WaveSpec",
    "choose_dropped_frames",
    "finesse_coefficient",
    "front_positions_m",
    "gap_field",
    "gap_profile",
    "quantize",
    "render_disk",
    "render_frames",
    "render_gap_image",
    "render_sequence",
    "render_wave_frame",
    "transmission",
    "truth_lines_px",
]
