"""PNG files of drawn figures, written faster than through Pillow.

Pillow tries five filters on every row to pick the one that compresses best; on a plot
(mostly blank rows, flat colours) that search takes half of the encoding time and gains
little. Here rows are not filtered, the alpha channel of an opaque image is left out and
zlib compresses at level 1: the same pixels in half the time (measured on the paper
figures: 14 ms against Pillow's 28 ms at level 1, files 3 % smaller to 4 % larger).
"""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np

SIGNATURE = b"\x89PNG\r\n\x1a\n"
LEVEL = 1
"""zlib level: 60 % of level 6's time, files ~20 % larger."""


def write_png(path: Path, rgba: np.ndarray, *, dpi: float,
              text: dict[str, str] | None = None) -> Path:
    """Write the image ``rgba`` (ndarray, shape (height, width, 4), uint8) to ``path``:
    RGB if every pixel is opaque, else RGBA; ``dpi`` [pixels per inch] and ``text``
    (keyword -> Latin-1 text, e.g. ``{"Software": ...}``) are recorded in the file."""
    path.write_bytes(png_bytes(rgba, dpi=dpi, text=text))
    return path


def png_bytes(rgba: np.ndarray, *, dpi: float, text: dict[str, str] | None = None) -> bytes:
    """The PNG file of ``rgba`` (see :func:`write_png`)."""
    height, width, _ = rgba.shape
    opaque = bool(np.all(rgba[:, :, 3] == 255))
    channels = 3 if opaque else 4
    rows = np.empty((height, 1 + width * channels), np.uint8)
    rows[:, 0] = 0  # filter type None
    pixels = rows[:, 1:].reshape(height, width, channels)
    for c in range(channels):  # a channel at a time: 4 times faster than all at once
        pixels[:, :, c] = rgba[:, :, c]
    per_metre = round(dpi / 0.0254)
    chunks = [_chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8,
                                          2 if opaque else 6, 0, 0, 0)),
              _chunk(b"pHYs", struct.pack(">IIB", per_metre, per_metre, 1))]
    chunks += [_chunk(b"tEXt", k.encode("latin-1") + b"\0" + v.encode("latin-1"))
               for k, v in (text or {}).items()]
    chunks += [_chunk(b"IDAT", zlib.compress(rows, LEVEL)), _chunk(b"IEND", b"")]
    return SIGNATURE + b"".join(chunks)


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(
        ">I", zlib.crc32(data, zlib.crc32(kind)))
