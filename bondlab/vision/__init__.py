"""bondlab.vision: bonding fronts on IR frames, their tracking and velocity, and the
unbonded length of a stopped front."""

from bondlab.vision.chronograph import plot_chronograph, plot_velocity
from bondlab.vision.front import (
    FRONT_METHODS,
    FrontPoint,
    LocatorSettings,
    front_position,
    line_profile,
)
from bondlab.vision.geometry import beam_edges, bonded_strips, measuring_lines
from bondlab.vision.locate import LineSet, front_contour, locate
from bondlab.vision.track import FrontTrack, track_fronts
from bondlab.vision.unbonded import (
    UnbondedLength,
    annotate_unbonded,
    measure_unbonded,
    read_image,
)
from bondlab.vision.velocity import STATUSES, LineVelocity, VelocityResult, front_velocity

__all__ = [
    "FRONT_METHODS",
    "STATUSES",
    "FrontPoint",
    "FrontTrack",
    "LineSet",
    "LineVelocity",
    "LocatorSettings",
    "UnbondedLength",
    "VelocityResult",
    "annotate_unbonded",
    "beam_edges",
    "bonded_strips",
    "front_contour",
    "front_position",
    "front_velocity",
    "line_profile",
    "locate",
    "measure_unbonded",
    "measuring_lines",
    "plot_chronograph",
    "plot_velocity",
    "read_image",
    "track_fronts",
]
