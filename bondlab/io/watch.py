"""Following a sequence folder while the camera writes it (``bondlab track --watch``).

:class:`FolderWatch` polls a lab folder (docs/design.md, "Sequence folder": numbered
``<name>NNNNNN.<ext>`` frames and a ``<name>.txt`` timestamp file that grows line by line)
and :meth:`FolderWatch.frames` yields every frame once it is complete, in frame-number
order, with its timestamp. Rules (documented in docs/formats.md, "Live tracking"):

* **Complete frames only.** A frame file is taken when its size and modification time
  are unchanged across two polls, or a higher-numbered frame file exists (cameras write
  frames one after the other), *and* it ends the way its format ends (JPEG end-of-image
  marker, PNG IEND chunk, BMP size from its header: a truncated JPEG still decodes) *and*
  it decodes (:func:`bondlab.io.sequence.read_image`: a truncated TIFF or PNG never
  does). A half-written file is never returned; one that never completes is left to the
  offline pass at the end, which names it.
* **Timestamps.** Only complete (newline-terminated) lines of the timestamp file are read;
  the file is parsed with :func:`bondlab.io.timestamps.parse_timestamps`, the same parser
  as offline (duplicated numbers keep their first line, 0-based indices are shifted by +1
  when no frame 000000 exists). A frame waits for its line when the line comes after the
  image, and a line waits for its image; a frame whose line never comes (a later frame's
  line exists) is skipped and reported (``missing_line``), as offline pairing excludes it.
  Without a timestamp file, ``fps`` gives frame N the time (N − 1)/fps, as offline. The
  choice is made when the first frame is complete: a timestamp file is used when one was
  given or exists then, or when no fps was given (the watch then waits for it).
* **Dropped frames** (numbers the camera skipped) are passed over as soon as a later frame
  is complete, and reported (``dropped``).
* **Late frames.** A frame file that appears after a later one was returned is not
  returned (reported as ``late``); the offline pass at the end includes it.
* **A restart of the numbering** — the first or the last frame returned is rewritten or
  deleted, a frame numbered below the first one appears, or the timestamp file loses
  lines or its first line changes (the camera began a new recording in the same folder;
  a timestamp file rewritten whole, with the same lines and new ones, is followed) —
  raises :class:`RecordingRestarted` (an :class:`~bondlab.errors.InputError`: one line,
  exit code 2). The folder then mixes two recordings, and the frames of the first one are
  overwritten, so neither can be measured from it: each recording needs its own folder.
* **Stop.** The generator ends when nothing in the folder changed for ``idle_s`` seconds
  (no new frame file, no file grew, no new timestamp line).

Times are those of the timestamp file (or of the fps), not yet relative to the first
frame: :class:`bondlab.io.Sequence` subtracts the first kept frame's time.
"""

from __future__ import annotations

import logging
import os
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import NoReturn

import numpy as np

from bondlab._validate import ARGUMENT
from bondlab.errors import InputError
from bondlab.io.dialects import parse_timestamps
from bondlab.io.images import _native_stderr, read_image
from bondlab.io.sequence import _FRAME_NAME

logger = logging.getLogger(__name__)

__all__ = ["ArrivedFrame", "FolderWatch", "RecordingRestarted", "WatchEvent"]


class RecordingRestarted(InputError):
    """The frame numbering restarted in a watched folder (a new recording over the old)."""


@dataclass(frozen=True)
class ArrivedFrame:
    """One complete frame of a watched folder.

    Attributes
    ----------
    number : int
        Camera frame number.
    time_s : float
        Its time as written in the timestamp file ((N − 1)/fps without one).
    image : ndarray
        The raw frame (as :func:`~bondlab.io.sequence.read_image` returns it).
    path : Path
        Its file.
    """

    number: int
    time_s: float
    image: np.ndarray = field(repr=False)
    path: Path


@dataclass(frozen=True)
class WatchEvent:
    """Something the watch noticed: ``kind`` is ``dropped``, ``missing_line``, ``late``
    (a frame file that came after a later one: not returned, the offline pass has it) or
    ``other_name``; ``frames`` the frame numbers concerned."""

    kind: str
    frames: tuple[int, ...]
    message: str


@dataclass
class _FileState:
    path: Path
    size: int
    mtime_ns: int
    stable: int = 0  # polls seen unchanged
    image: np.ndarray | None = None  # decoded, while it waits for its timestamp line


def _ends_complete(path: Path) -> bool:
    """The file ends the way its format ends: a JPEG with its end-of-image marker, a PNG
    with its IEND chunk, a BMP at the size its header gives (a truncated JPEG decodes,
    grey below the cut, so decoding alone cannot tell). TIFF: decoding tells."""
    ext = path.suffix.lower()
    try:
        with open(path, "rb") as handle:
            if ext in (".jpg", ".jpeg"):
                handle.seek(-2, os.SEEK_END)
                return handle.read(2) == b"\xff\xd9"
            if ext == ".png":
                handle.seek(-12, os.SEEK_END)
                return handle.read(12)[4:8] == b"IEND"
            if ext == ".bmp":
                head = handle.read(6)
                return len(head) == 6 and int.from_bytes(head[2:6], "little") <= \
                    os.fstat(handle.fileno()).st_size
    except OSError:
        return False  # shorter than the marker, or gone
    return True


class FolderWatch:
    """Follow a sequence folder and yield its frames as they are completed.

    Parameters
    ----------
    folder : str or Path
        The folder the camera writes (it may not exist yet).
    name : str, optional
        Sequence name; default: the name of the first frame file seen.
    fps : float, optional
        Fixed frame rate, used only when there is no timestamp file.
    timestamps : str or Path, optional
        Timestamp file (default ``<name>.txt`` in the folder).
    idle_s : float, optional
        Stop when nothing changed for this long.
    poll_s : float, optional
        Interval between two looks at the folder.
    clock, sleep : callable, optional
        Time source and sleep (for tests).

    Attributes
    ----------
    events : list of WatchEvent
        Dropped frames, missing lines, other sequence names seen.
    on_event : callable or None
        Called with every new :class:`WatchEvent`.

    Examples
    --------
    >>> import tempfile, pathlib, tifffile, numpy as np
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> for n in (1, 2, 4):
    ...     tifffile.imwrite(d / f"ir{n:06d}.tif", np.full((4, 6), n, np.uint16))
    >>> _ = (d / "ir.txt").write_text("1 0.0\\n2 0.1\\n4 0.3\\n")
    >>> watch = FolderWatch(d, idle_s=0.05, poll_s=0.01)
    >>> [(f.number, f.time_s) for f in watch.frames()]
    [(1, 0.0), (2, 0.1), (4, 0.3)]
    >>> [e.kind for e in watch.events]
    ['dropped']
    """

    def __init__(self, folder, *, name: str | None = None, fps: float | None = None,
                 timestamps=None, idle_s: float = 5.0, poll_s: float = 0.02,
                 clock: Callable[[], float] = time.monotonic,
                 sleep: Callable[[float], None] = time.sleep):
        if not (idle_s > 0 and poll_s > 0):
            raise InputError(ARGUMENT, "idle_s", "a positive time in seconds", got=idle_s)
        if fps is not None and not (np.isfinite(fps) and fps > 0):
            raise InputError(ARGUMENT, "fps", "a positive frame rate", got=fps)
        self.folder = Path(folder)
        self.name = name
        self.fps = fps
        self._stamp_given = None if timestamps is None else Path(timestamps)
        self.idle_s = float(idle_s)
        self.poll_s = float(poll_s)
        self._clock, self._sleep = clock, sleep
        self.events: list[WatchEvent] = []
        self.on_event: Callable[[WatchEvent], None] | None = None
        self._files: dict[int, _FileState] = {}
        self._returned: dict[int, tuple[int, int]] = {}  # number -> (size, mtime_ns)
        self._frontier: int | None = None  # last number returned or passed over
        self._others: set[str] = set()
        self._late: set[int] = set()
        self._use_stamps: bool | None = None
        self._stamp_bytes = b""
        self._stamp_parsed = 0  # bytes of complete lines parsed
        self._times: dict[int, float] = {}
        self._ordered_times: list[float] = []  # seconds-only layout
        self._numbered = True
        self._max_line: int | None = None

    # -- public --
    @property
    def stamp_path(self) -> Path | None:
        """The timestamp file followed (None until the sequence name is known)."""
        if self._stamp_given is not None:
            return self._stamp_given
        return None if self.name is None else self.folder / f"{self.name}.txt"

    def frames(self) -> Iterator[ArrivedFrame]:
        """Yield complete frames in number order until the folder is idle for ``idle_s``.

        Raises
        ------
        RecordingRestarted
            A returned frame was rewritten or removed, or the timestamp file lost lines.
        InputError
            A complete timestamp line that cannot be read.
        """
        last_change = self._clock()
        while True:
            changed = self._poll()
            progressed = False
            for arrived in self._ready():
                progressed = True
                yield arrived
            now = self._clock()
            if changed or progressed:
                last_change = now
            elif now - last_change >= self.idle_s:
                return
            self._sleep(self.poll_s)

    # -- one look at the folder --
    def _poll(self) -> bool:
        changed = self._scan_frames()
        return self._read_stamps() or changed

    def _scan_frames(self) -> bool:
        present: dict[int, os.DirEntry] = {}
        try:
            entries = list(os.scandir(self.folder))
        except (FileNotFoundError, NotADirectoryError):
            entries = []
        for entry in entries:
            match = _FRAME_NAME.match(entry.name)
            if not match or not entry.is_file():
                continue
            if self.name is None:
                self.name = match["name"]
            if match["name"] != self.name:
                if match["name"] not in self._others:
                    self._others.add(match["name"])
                    self._event("other_name", (), f"{entry.name}: another sequence name "
                                f"than {self.name!r}, ignored")
                continue
            present[int(match["number"])] = entry
        self._check_returned(present)
        changed = False
        for number, entry in present.items():
            if number in self._returned:
                continue
            st = entry.stat()
            state = self._files.get(number)
            if state is None and self._frontier is not None and number < self._frontier:
                if number < min(self._returned):
                    self._restarted(f"frame {number} appeared")
                if number not in self._late:
                    self._late.add(number)
                    self._event("late", (number,), f"frame {number} arrived after frame "
                                f"{self._frontier}: not tracked live (the final pass has it)")
                continue
            if state is None or (state.size, state.mtime_ns) != (st.st_size, st.st_mtime_ns):
                self._files[number] = _FileState(Path(entry.path), st.st_size, st.st_mtime_ns)
                changed = True
            else:
                state.stable += 1
        for number in [n for n in self._files if n not in present]:
            del self._files[number]  # a file not yet returned went away (renamed temp)
        return changed

    def _check_returned(self, present: dict) -> None:
        """A new recording over this one rewrites its first frame (or clears the folder):
        the first and the last frame returned are checked on every poll."""
        if not self._returned:
            return
        frontier = self._frontier
        assert frontier is not None  # set with the first frame returned
        for number in {min(self._returned), frontier}:
            entry = present.get(number)
            if entry is None:
                self._restarted(f"frame {number} was removed")
            st = entry.stat()
            if (st.st_size, st.st_mtime_ns) != self._returned[number]:
                self._restarted(f"{entry.name} was rewritten")

    def _read_stamps(self) -> bool:
        path = self.stamp_path
        if path is None or self._use_stamps is False:
            return False
        try:
            size = path.stat().st_size
        except (FileNotFoundError, NotADirectoryError):
            if self._stamp_bytes:
                self._restarted(f"{path.name} was removed")
            return False
        held = len(self._stamp_bytes)
        if size == held:
            return False
        with open(path, "rb") as handle:
            if size < held:  # rewritten: in progress if it is still a prefix of ours
                content = handle.read()
                if self._stamp_bytes.startswith(content):
                    return False
                self._restarted(f"{path.name} shrank from {held} to {size} bytes")
            head = handle.read(min(held, 64))
            if head != self._stamp_bytes[: len(head)]:  # a new file from its first line
                self._restarted(f"{path.name} was rewritten")
            handle.seek(held)
            self._stamp_bytes += handle.read(size - held)
        end = self._stamp_bytes.rfind(b"\n") + 1
        if end > self._stamp_parsed:
            self._stamp_parsed = end
            self._parse(self._stamp_bytes[:end].decode("utf-8", errors="replace"), path)
        return True

    def _parse(self, text: str, path: Path) -> None:
        try:
            table = parse_timestamps(text, source=str(path))
        except InputError:
            lines = [ln.split("#", 1)[0].strip() for ln in text.splitlines()]
            if sum(1 for ln in lines if ln) <= 1:
                return  # only a header line so far: nothing to pair yet
            raise
        self._numbered = table.numbered
        if not table.numbered:
            self._ordered_times = table.times_s.tolist()
            return
        numbers = table.frame_numbers
        if numbers.size and numbers.min() == 0 and 0 not in self._files \
                and 0 not in self._returned:
            numbers = numbers + 1  # 0-based indices, as pair_by_number shifts them
        times: dict[int, float] = {}
        for number, t in zip(numbers.tolist(), table.times_s.tolist(), strict=True):
            times.setdefault(number, t)  # a duplicated number keeps its first line
        self._times = times
        self._max_line = int(numbers.max()) if numbers.size else None

    # -- what can be returned now --
    def _ready(self) -> Iterator[ArrivedFrame]:
        numbers = sorted(n for n in self._files if self._frontier is None or n > self._frontier)
        for k, number in enumerate(numbers):
            state = self._files[number]
            later = k + 1 < len(numbers)
            if not (state.stable >= 1 or later):
                return
            if state.image is None:
                state.image = self._decode(state.path)
                if not self._unchanged(state):
                    return  # written again between the poll's look and the decode
            image = state.image
            if image is None:
                return
            if self._use_stamps is None:
                given = self._stamp_given is not None
                path = self.stamp_path
                assert path is not None  # the sequence name is known once a frame is
                self._use_stamps = given or self.fps is None or path.is_file()
                if self._use_stamps and not self._stamp_bytes:
                    self._read_stamps()
            if self._use_stamps:
                t = self._time_of(number)
                if t is None:
                    if self._numbered and self._max_line is not None and \
                            self._max_line > number:
                        self._pass_over(number, "missing_line",
                                        f"frame {number} has no timestamp line: skipped")
                        continue
                    return  # its line is not written yet
            else:
                assert self.fps is not None  # no timestamps are used only with an fps
                t = (number - 1) / float(self.fps)
            self._note_drops(number)
            self._frontier = number
            self._returned[number] = (state.size, state.mtime_ns)
            del self._files[number]
            yield ArrivedFrame(number, float(t), image, state.path)

    def _time_of(self, number: int) -> float | None:
        if self._numbered:
            return self._times.get(number)
        k = len(self._returned)  # seconds-only: the k-th line is the k-th frame
        return self._ordered_times[k] if k < len(self._ordered_times) else None

    @staticmethod
    def _unchanged(state: _FileState) -> bool:
        """The file is still the one the poll saw; if not, its state starts over."""
        try:
            st = state.path.stat()
        except OSError:
            st = None
        if st is not None and (st.st_size, st.st_mtime_ns) == (state.size, state.mtime_ns):
            return True
        state.image, state.stable = None, 0
        if st is not None:
            state.size, state.mtime_ns = st.st_size, st.st_mtime_ns
        return False

    def _decode(self, path: Path) -> np.ndarray | None:
        if not _ends_complete(path):
            return None
        said: list[str] = []
        try:
            if path.suffix.lower() in (".tif", ".tiff"):
                return read_image(path)
            with _native_stderr(said):  # libpng/libjpeg complaints about a partial file
                return read_image(path)
        except InputError:
            return None  # not complete yet (or never: the offline pass names it)

    def _note_drops(self, number: int) -> None:
        if self._frontier is not None and number > self._frontier + 1:
            gap = tuple(range(self._frontier + 1, number))
            self._event("dropped", gap, f"frame(s) {list(gap)} dropped by the camera")

    def _pass_over(self, number: int, kind: str, message: str) -> None:
        self._note_drops(number)
        self._frontier = number
        self._returned[number] = (self._files[number].size, self._files[number].mtime_ns)
        del self._files[number]
        self._event(kind, (number,), message)

    def _event(self, kind: str, frames: tuple[int, ...], message: str) -> None:
        level = logging.INFO if kind == "other_name" else logging.WARNING
        logger.log(level, "%s: %s", self.folder, message)
        event = WatchEvent(kind, frames, message)
        self.events.append(event)
        if self.on_event is not None:
            self.on_event(event)

    def _restarted(self, what: str) -> NoReturn:
        raise RecordingRestarted(
            str(self.folder), "frame numbering",
            "one recording per folder (a new recording needs its own folder)",
            got=f"{what} after frame {self._frontier}: the camera restarted the numbering",
        )
