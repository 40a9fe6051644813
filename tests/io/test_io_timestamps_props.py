"""Property tests of the timestamp parser: round trip, and never a crash on any text."""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bondlab.errors import InputError
from bondlab.io.timestamps import LAYOUTS, format_timestamps, parse_timestamps


@st.composite
def recordings(draw):
    n = draw(st.integers(1, 25))
    numbers = sorted(draw(st.sets(st.integers(0, 999_999), min_size=n, max_size=n)))
    steps = draw(st.lists(st.integers(1, 10_000_000), min_size=n - 1, max_size=n - 1))
    t0 = draw(st.integers(0, 1_000_000))
    ticks = np.cumsum([t0, *steps])  # microseconds, strictly increasing, < 12 h span
    layout = draw(st.sampled_from(LAYOUTS))
    separator = draw(st.sampled_from(["\t", " ", ";", ","]))
    decimal_comma = separator != "," and draw(st.booleans())
    header = draw(st.sampled_from([None, "frame time_s", "Index;Time"]))
    clock_start_s = draw(st.integers(0, 86399))
    return numbers, ticks * 1e-6, layout, separator, decimal_comma, header, clock_start_s


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    recordings(),
    st.lists(st.sampled_from(["", "# note", "   ", "#"]), max_size=3),
    st.sampled_from([None, "frame\ttime", "Frame;Time (s)", "index, time"]),
)
def test_round_trip(recording, extra_lines, raw_header):
    numbers, times, layout, separator, decimal_comma, header, clock_start_s = recording
    text = format_timestamps(numbers, times, layout=layout, separator=separator,
                             decimal_comma=decimal_comma, header=header,
                             clock_start_s=clock_start_s)
    lines = text.splitlines()
    head = [] if raw_header is None else [raw_header]
    text = "\n".join([*extra_lines, *head, *lines[:1], *extra_lines, *lines[1:]]) + "\n"
    table = parse_timestamps(text, source="rt.txt")
    assert table.layout == layout
    if layout == "seconds":
        assert table.frame_numbers.tolist() == list(range(1, len(numbers) + 1))
    else:
        assert table.frame_numbers.tolist() == numbers
    np.testing.assert_allclose(table.times_s - table.times_s[0], times - times[0],
                               rtol=0, atol=2e-6)


_ALPHABET = st.sampled_from(list("0123456789.,;: \t\n#-+eE:abfilmpt_\ufeff\r"))


@settings(max_examples=400, deadline=None)
@given(st.one_of(st.text(max_size=200), st.text(_ALPHABET, max_size=200)))
def test_never_crashes(text):
    try:
        table = parse_timestamps(text, source="fuzz.txt")
    except InputError as exc:
        assert str(exc).startswith("fuzz.txt: ")
        assert "\n" not in str(exc).split(", got ")[0]
    else:
        assert len(table) >= 1
        assert np.all(np.isfinite(table.times_s))
        assert table.frame_numbers.dtype == np.int64
