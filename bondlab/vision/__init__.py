"""bondlab.vision: bonding fronts on IR frames, their tracking and velocity, and the
unbonded length of a stopped front."""

from bondlab.vision.chronograph import plot_chronograph, plot_velocity
from bondlab.vision.front import (
    FRONT_METHODS,
    FrontPoint,
    front_contour,
    front_position,
    line_profile,
)
from bondlab.vision.track import (
    STATUSES,
    FrontTrack,
    LineVelocity,
    VelocityResult,
    beam_edges,
    bonded_strips,
    front_velocity,
    measuring_lines,
    track_fronts,
)
from bondlab.vision.unbonded import (
    UnbondedLength,
    annotate_unbonded,
    measure_unbonded,
    read_image,
)

__all__ = [
    "FRONT_METHODS",
    "STATUSES",
    "FrontPoint",
    "FrontTrack",
    "LineVelocity",
    "UnbondedLength",
    "VelocityResult",
    "annotate_unbonded",
    "beam_edges",
    "bonded_strips",
    "front_contour",
    "front_position",
    "front_velocity",
    "line_profile",
    "measure_unbonded",
    "measuring_lines",
    "plot_chronograph",
    "plot_velocity",
    "read_image",
    "track_fronts",
]
