"""One image file as a checked 8- or 16-bit grayscale array, and the decoder checks the
sequence readers share (a truncated TIFF or a bad video is one InputError line, never a log
page or a traceback: docs/design.md, "errors").
"""

from __future__ import annotations

import contextlib
import logging
import os
import re
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

import cv2
import numpy as np
import tifffile

from bondlab._validate import ARGUMENT
from bondlab.errors import InputError

__all__ = ["IMAGE_EXTENSIONS", "read_image"]

#: Extensions of frame files in a sequence folder (lower case).
IMAGE_EXTENSIONS = ("tif", "tiff", "png", "bmp", "jpg", "jpeg")
_GRAY_DTYPES = (np.dtype(np.uint8), np.dtype(np.uint16))
_EXPECTED_IMAGE = "a readable 8- or 16-bit grayscale image"


class _LogRecords(logging.Handler):
    def __init__(self):
        super().__init__(logging.WARNING)
        self.messages: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.messages.append(re.sub(r"^<[^>]*>\s*", "", record.getMessage()))


@contextlib.contextmanager
def _tifffile_checked(source: str, expected: str = _EXPECTED_IMAGE) -> Iterator[None]:
    """Refuse a TIFF that tifffile only warns about (a truncated stack loses its last
    pages with an "invalid page offset" log line and no exception): one InputError line
    instead of the log lines on stderr."""
    logger = logging.getLogger("tifffile")
    handler = _LogRecords()
    propagate = logger.propagate
    logger.addHandler(handler)
    logger.propagate = False
    try:
        yield
    finally:
        logger.removeHandler(handler)
        logger.propagate = propagate
    if handler.messages:
        raise InputError(source, "file", expected,
                         got=f"truncated or corrupt TIFF ({handler.messages[0]})")


@contextlib.contextmanager
def _native_stderr(lines: list[str]) -> Iterator[None]:
    """Collect what native code (OpenCV, FFmpeg) writes on file descriptor 2 into
    ``lines`` instead of the terminal: a bad video is one InputError line, not a page
    of decoder messages."""
    with contextlib.suppress(AttributeError, OSError, ValueError):
        sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile() as capture:
        os.dup2(capture.fileno(), 2)
        try:
            yield
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            capture.seek(0)
            text = capture.read().decode("utf-8", errors="replace")
            lines.extend(line.strip() for line in text.splitlines() if line.strip())


def _decoder_said(lines: list[str]) -> str | None:
    if not lines:
        return None
    return "decoder: " + re.sub(r"^\[[^\]]*@ 0x[0-9a-fA-F]+\]\s*", "", lines[0])[:100]


def _check_gray(image: np.ndarray | None, source: str) -> np.ndarray:
    if image is None:
        raise InputError(source, "image", _EXPECTED_IMAGE, got="unreadable or truncated file")
    if image.ndim != 2:
        raise InputError(source, "image", "one 2D grayscale frame", got=f"shape {image.shape}")
    if image.dtype not in _GRAY_DTYPES:
        raise InputError(source, "image", "uint8 or uint16 pixels", got=str(image.dtype))
    return image


def read_image(path: str | Path, *, colour: str = "refuse") -> np.ndarray:
    """Read one 8- or 16-bit grayscale image (TIFF with tifffile, others with OpenCV).

    Parameters
    ----------
    path : str or Path
        Image file (tif, tiff, png, bmp, jpg).
    colour : {"refuse", "mean"}
        What a picture of 3 or 4 channels (RGB, RGBA; 8- or 16-bit) gives: an InputError
        (the default: the frames of a sequence), or the unweighted mean of its first three
        channels, alpha dropped, as float64 (an IR camera that writes its gray level into
        three equal channels gives back exactly that level; a true colour picture gives
        that mean, not a luminance).

    Returns
    -------
    ndarray of uint8 or uint16, shape (rows, cols)
        float64 for a colour picture read with ``colour="mean"``.

    Raises
    ------
    InputError
        Missing, corrupt or truncated file; not 2D grayscale (nor colour under
        ``colour="mean"``); not 8/16-bit; ``colour`` not one of the policies.

    Examples
    --------
    >>> import tempfile, pathlib, tifffile, numpy as np
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "a000001.tif"
    >>> tifffile.imwrite(p, np.zeros((4, 6), np.uint16))
    >>> read_image(p).shape
    (4, 6)
    """
    path = Path(path)
    source = str(path)
    if colour not in ("refuse", "mean"):
        raise InputError(ARGUMENT, "colour", "one of refuse, mean", colour)
    if not path.is_file():
        raise InputError(source, "file", "an existing image file")
    ext = path.suffix.lower().lstrip(".")
    image = None
    if ext in ("tif", "tiff"):
        try:
            with _tifffile_checked(source):
                image = tifffile.imread(path)
        except InputError:
            raise
        except Exception as exc:  # tifffile raises many types on corrupt files
            raise InputError(source, "image", _EXPECTED_IMAGE, got=type(exc).__name__) from None
    elif ext in IMAGE_EXTENSIONS:
        image = cv2.imread(source, cv2.IMREAD_UNCHANGED)
    else:
        raise InputError(source, "extension", f"one of {IMAGE_EXTENSIONS}", got=ext)
    if colour == "mean" and image is not None and image.ndim == 3 and image.shape[-1] in (3, 4):
        _check_gray(image[..., 0], source)  # 8- or 16-bit channels
        return image[..., :3].mean(axis=-1)
    return _check_gray(image, source)

