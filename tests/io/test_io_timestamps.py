"""Timestamp files: every layout of docs/design.md, pairing, drops, duplicates, errors."""

import numpy as np
import pytest

from bondlab.errors import InputError
from bondlab.io.timestamps import (
    detect_long_intervals,
    format_timestamps,
    missing_numbers,
    pair_by_number,
    pair_in_order,
    parse_timestamps,
    read_timestamps,
)

TIMES = [0.0, 0.083333, 0.166667, 0.25]


@pytest.mark.parametrize(
    ("text", "layout", "numbers"),
    [
        ("1 0.0\n2 0.083333\n3 0.166667\n4 0.25\n", "index seconds", [1, 2, 3, 4]),
        ("1\t0,0\n2\t0,083333\n3\t0,166667\n4\t0,25\n", "index seconds", [1, 2, 3, 4]),
        ("1;0,0\n2;0,083333\n3;0,166667\n4;0,25\n", "index seconds", [1, 2, 3, 4]),
        ("1,0.0\n2,0.083333\n3,0.166667\n4,0.25\n", "index seconds", [1, 2, 3, 4]),
        ("1, 0.0\n2, 0.083333\n3, 0.166667\n4, 0.25\n", "index seconds", [1, 2, 3, 4]),
        ("0.0\n0.083333\n0.166667\n0.25\n", "seconds", [1, 2, 3, 4]),
        ("0,0\n0,083333\n0,166667\n0,25\n", "seconds", [1, 2, 3, 4]),
        ("a000001.tif 0.0\na000002.tif 0.083333\na000003.tif 0.166667\na000004.tif 0.25\n",
         "filename seconds", [1, 2, 3, 4]),
        ("img000005.png,0.0\nimg000006.png,0.083333\nimg000007.png,0.166667\n"
         "img000008.png,0.25\n", "filename seconds", [5, 6, 7, 8]),
        ("1 10:00:00.000000\n2 10:00:00.083333\n3 10:00:00.166667\n4 10:00:00.250000\n",
         "index clock", [1, 2, 3, 4]),
        ("1;10:00:00,000000\n2;10:00:00,083333\n3;10:00:00,166667\n4;10:00:00,250000\n",
         "index clock", [1, 2, 3, 4]),
        ("1,10:00:00.0\n2,10:00:00.083333\n3,10:00:00.166667\n4,10:00:00.25\n",
         "index clock", [1, 2, 3, 4]),
    ],
)
def test_every_layout_separator_and_decimal(text, layout, numbers):
    table = parse_timestamps(text, source="t.txt")
    assert table.layout == layout
    assert table.frame_numbers.tolist() == numbers
    times = table.times_s - table.times_s[0]
    np.testing.assert_allclose(times, TIMES, rtol=0, atol=1e-9)


def test_comments_header_blank_lines_and_bom():
    text = "\ufeff# camera: IR-2448\nFrame\tTime (s)\n\n1\t0.0  # first\n# gap\n2\t0.1\n"
    table = parse_timestamps(text)
    assert table.header == "Frame\tTime (s)"
    assert table.frame_numbers.tolist() == [1, 2]
    assert table.line_numbers.tolist() == [4, 6]
    np.testing.assert_allclose(table.times_s, [0.0, 0.1], atol=1e-12)


def test_integer_first_time_with_comma_separator():
    # "1,0" alone would read as 1.0 s; the other lines show the comma is a separator
    table = parse_timestamps("1,0\n2,0.5\n3,1.0\n")
    assert table.layout == "index seconds"
    np.testing.assert_allclose(table.times_s, [0.0, 0.5, 1.0], atol=1e-12)


def test_clock_crossing_midnight():
    text = "1 23:59:59.900000\n2 23:59:59.983333\n3 00:00:00.066667\n4 00:00:00.150000\n"
    table = parse_timestamps(text, source="m.txt")
    assert table.midnight_wraps == (3,)
    np.testing.assert_allclose(np.diff(table.times_s), [0.083333, 0.083334, 0.083333],
                               atol=1e-9)
    _, _, _, report = pair_by_number([1, 2, 3, 4], table)
    assert report.midnight_wraps == [3]
    assert any("midnight" in c for c in report.corrections)
    assert report.backwards == []


@pytest.mark.parametrize(
    ("text", "line"),
    [
        ("1 0.0\n2 zero\n", 2),
        ("1 0.0\n2 0.1 0.2\n", 2),
        ("1 0.0\n2 nan\n", 2),
        ("1 0.0\n2 inf\n", 2),
        ("1 0.0\n2 1_0\n", 2),
        ("1 0.0\n2 25:00:00\n", 2),
        ("1 0.0\n2 10:61:00\n", 2),
        ("1 0.0\n0.1\n", 2),  # layout change
        ("# only a comment\nframe time\nstill text\n", 3),
    ],
)
def test_unreadable_line_names_file_and_line(text, line):
    with pytest.raises(InputError) as err:
        parse_timestamps(text, source="cam.txt")
    message = str(err.value)
    assert message.startswith("cam.txt: line ")
    assert err.value.field == f"line {line}"
    assert "\n" not in message


def test_empty_file_is_refused():
    with pytest.raises(InputError, match="at least one timestamp line"):
        parse_timestamps("# nothing\n\n", source="e.txt")


def test_read_timestamps_file(tmp_path):
    path = tmp_path / "ir.txt"
    path.write_text("1 0.0\n2 0.1\n", encoding="utf-8")
    assert len(read_timestamps(path)) == 2
    with pytest.raises(InputError, match="readable timestamp file"):
        read_timestamps(tmp_path / "missing.txt")
    binary = tmp_path / "bin.txt"
    binary.write_bytes(b"\x00\x01\x02")
    with pytest.raises(InputError, match=r"bin\.txt"):
        read_timestamps(binary)


def test_pairing_missing_lines_files_and_drops():
    # files 1..4, 6, 9; lines 1, 2, 4, 5, 6, 9 -> dropped 7, 8; line missing 3; file missing 5
    table = parse_timestamps("1 0.0\n2 0.1\n4 0.3\n5 0.4\n6 0.5\n9 0.8\n")
    kept, times, idx, report = pair_by_number([9, 1, 2, 3, 4, 6], table)
    assert kept.tolist() == [1, 2, 4, 6, 9]
    np.testing.assert_allclose(times, [0.0, 0.1, 0.3, 0.5, 0.8], atol=1e-12)
    assert idx.tolist() == [1, 2, 4, 5, 0]
    assert report.dropped_frames == [7, 8]
    assert report.missing_lines == [3]
    assert report.missing_files == [5]
    assert report.n_frames == 5 and report.n_files == 6 and report.n_lines == 6
    assert report.long_intervals == []
    assert not report.clean
    assert report.to_dict()["missing_files"] == [5]


def test_duplicates_keep_first():
    table = parse_timestamps("1 0.0\n2 0.1\n2 0.05\n3 0.2\n4 0.3\n")
    _, times, _, report = pair_by_number([1, 2, 3, 4], table)
    assert report.duplicates == [2]
    np.testing.assert_allclose(times, [0.0, 0.1, 0.2, 0.3], atol=1e-12)
    assert report.backwards == []


@pytest.mark.parametrize(("text", "line", "frame"), [
    ("1 0.0\n2 0.1\n2 0.15\n3 0.05\n4 0.3\n", "line 4", "frame 3 at 0.05 s"),
    ("1 0.5\n2 0.5\n3 0.5\n", "line 2", "frame 2 at 0.5 s"),       # all equal
    ("# t\n1 0.0\n2 0.3\n3 0.2\n4 0.1\n", "line 4", "frame 3"),  # a swap
])
def test_backwards_or_equal_times_are_refused(text, line, frame):
    table = parse_timestamps(text, source="w.txt")
    with pytest.raises(InputError, match=f"^w.txt: {line}: expected times increasing.*{frame}"):
        pair_by_number([1, 2, 3, 4], table)
    with pytest.raises(InputError, match=r"^w.txt: line \d+: expected "):
        pair_in_order(len(table), table)


def test_zero_based_indices_are_shifted():
    table = parse_timestamps("0 0.0\n1 0.1\n2 0.2\n")
    kept, _, _, report = pair_by_number([1, 2, 3], table)
    assert kept.tolist() == [1, 2, 3]
    assert report.index_offset == 1
    assert report.dropped_frames == []


def test_long_intervals_at_consecutive_numbers():
    table = parse_timestamps("1 0.0\n2 0.1\n3 0.2\n4 0.4\n5 0.5\n7 0.7\n")
    _, _, _, report = pair_by_number([1, 2, 3, 4, 5, 7], table)
    assert report.long_intervals == [4]  # 3 -> 4 took 0.2 s; 5 -> 7 is a visible drop
    assert report.dropped_frames == [6]
    numbers, median = detect_long_intervals([1, 2, 3, 4], [0.0, 0.1, 0.2, 0.3])
    assert numbers == [] and median == pytest.approx(0.1, abs=1e-12)
    assert detect_long_intervals([1], [0.0]) == ([], None)


def test_seconds_only_pairs_in_order_or_refuses():
    table = parse_timestamps("0.0\n0.1\n0.3\n")
    kept, _, _, report = pair_by_number([1, 2, 4], table)
    assert kept.tolist() == [1, 2, 4]
    assert report.dropped_frames == [3]
    assert any("in order" in c for c in report.corrections)
    with pytest.raises(InputError, match="4 lines"):
        pair_by_number([1, 2, 3, 5], parse_timestamps("0.0\n0.1\n"))


def test_no_common_frame_is_refused():
    with pytest.raises(InputError, match="shared with the images"):
        pair_by_number([10, 11], parse_timestamps("1 0.0\n2 0.1\n", source="x.txt"))


def test_pair_in_order_for_stacks():
    numbers, times, report = pair_in_order(4, fps=8.0)
    assert numbers.tolist() == [1, 2, 3, 4]
    np.testing.assert_allclose(times, [0.0, 0.125, 0.25, 0.375], atol=1e-12)
    table = parse_timestamps("1 0.0\n2 0.1\n5 0.4\n")
    numbers, times, report = pair_in_order(3, table, source="s.tif")
    assert numbers.tolist() == [1, 2, 5] and report.dropped_frames == [3, 4]
    with pytest.raises(InputError, match="one per frame"):
        pair_in_order(4, table, source="s.tif")
    with pytest.raises(InputError, match="fps: expected a timestamp file or a positive fps"):
        pair_in_order(4, source="s.tif")
    with pytest.raises(InputError, match="increasing"):
        pair_in_order(2, parse_timestamps("2 0.0\n1 0.1\n"), source="s.tif")


def test_missing_numbers():
    assert missing_numbers([3, 1, 7]) == [2, 4, 5, 6]
    assert missing_numbers([]) == []


@pytest.mark.parametrize("layout", ["index seconds", "filename seconds", "seconds",
                                    "index clock", "filename clock"])
@pytest.mark.parametrize(("separator", "decimal_comma"),
                         [("\t", False), (" ", True), (";", True), (",", False)])
def test_format_parse_round_trip(layout, separator, decimal_comma):
    numbers = [1, 2, 4, 5]
    times = [0.0, 0.0834, 0.2501, 0.3333]
    text = format_timestamps(numbers, times, layout=layout, separator=separator,
                             decimal_comma=decimal_comma, clock_start_s=86399.9)
    table = parse_timestamps(text)
    assert table.layout == layout
    expected_numbers = [1, 2, 3, 4] if layout == "seconds" else numbers
    assert table.frame_numbers.tolist() == expected_numbers
    np.testing.assert_allclose(table.times_s - table.times_s[0], times, atol=2e-6)


def test_format_refuses_bad_options():
    with pytest.raises(InputError, match="layout"):
        format_timestamps([1], [0.0], layout="nope")
    with pytest.raises(InputError, match="decimal_comma"):
        format_timestamps([1], [0.0], separator=",", decimal_comma=True)
