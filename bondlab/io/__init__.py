"""bondlab.io: IR image sequences, timestamps and pixel calibration."""

from bondlab.io.calibration import (
    Calibration,
    calibrate_disk,
    calibrate_disk_file,
    manual_calibration,
)
from bondlab.io.sequence import Sequence, open_sequence, read_image
from bondlab.io.timestamps import (
    TimestampReport,
    TimestampTable,
    format_timestamps,
    pair_by_number,
    pair_in_order,
    parse_timestamps,
    read_timestamps,
)

__all__ = [
    "Calibration",
    "Sequence",
    "TimestampReport",
    "TimestampTable",
    "calibrate_disk",
    "calibrate_disk_file",
    "format_timestamps",
    "manual_calibration",
    "open_sequence",
    "pair_by_number",
    "pair_in_order",
    "parse_timestamps",
    "read_image",
    "read_timestamps",
]
