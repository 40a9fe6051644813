"""Timestamp files of the lab camera: parsing, pairing with frames, drop detection.

The camera writes ``<name>.txt`` next to the frames, one line per *recorded* frame
(docs/design.md, "Sequence folder"). Accepted line layouts::

    index seconds               1  0.000
    filename seconds            img000001.tif  0.000
    seconds                     0.000
    index HH:MM:SS.ffffff       1  13:02:11.250000   (``filename HH:MM:SS`` too)

Separators: tab, semicolon, whitespace or comma. Decimal point or decimal comma.
``#`` starts a comment; one header line (text before the first data line) is skipped.

Rules (documented, tested):

* The field separator of a line is a tab or semicolon if the line has one; else a comma
  if commas separate fields in this file; else whitespace. Commas separate fields when
  some line (without tab/semicolon, whose comma-split fields hold no whitespace) has
  more than one comma, a comma followed by a space, a filename first field, or a second
  field containing ``.`` or ``:``. Otherwise a comma is a decimal comma (``0,083`` →
  0.083 s, ``1 0,083`` → frame 1 at 0.083 s).
* Every data line of a file must have the same layout; the first data line decides.
* Clock times that decrease by more than 12 h are taken as a midnight crossing and get
  +24 h (reported in :attr:`TimestampReport.midnight_wraps`).
* Pairing with image files is by frame number. A file without a line and a line without a
  file are both excluded (never invented) and reported. A duplicated number keeps its first
  line. If the indices contain 0 and no file is numbered 0, the indices are 0-based and
  are shifted by +1 (reported). A ``seconds``-only file has no numbers: it pairs with the
  files in order and must then have exactly one line per file.
* Times must increase with the frame number: a kept frame whose time is not later than
  the previous kept frame's (times that go backwards, or equal times) is refused with
  one :class:`~bondlab.errors.InputError` naming the file, the line and the frame. Such
  a file cannot say which of the two times is wrong, and excluding one frame would keep
  the other's wrong time; nothing is corrected. (Clock times that decrease by more than
  12 h are a midnight crossing, above, not a backwards time.)
* Frame numbers above :data:`MAX_FRAME_NUMBER` make a line unreadable.
* Any other line that cannot be read raises :class:`~bondlab.errors.InputError`
  naming the file and the line.

The code: :mod:`bondlab.io.dialects` (the line layouts, read and written) and
:mod:`bondlab.io.pairing` (lines with frames, drops); their public names are here too.
"""

from bondlab.io.dialects import (
    LAYOUTS,
    MAX_FRAME_NUMBER,
    TimestampTable,
    format_timestamps,
    parse_timestamps,
    read_timestamps,
)
from bondlab.io.pairing import (
    TimestampReport,
    detect_long_intervals,
    missing_numbers,
    pair_by_number,
    pair_in_order,
)

__all__ = [
    "LAYOUTS",
    "MAX_FRAME_NUMBER",
    "TimestampReport",
    "TimestampTable",
    "detect_long_intervals",
    "format_timestamps",
    "missing_numbers",
    "pair_by_number",
    "pair_in_order",
    "parse_timestamps",
    "read_timestamps",
]
