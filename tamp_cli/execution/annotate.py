"""Text and marks drawn onto rendered pictures with Pillow: a step label on animation frames, and a caption
band with rings around named objects for final.png.

Fonts are Pillow's built-in scalable font (``ImageFont.load_default(size=...)``, Pillow >= 10.1 with
FreeType), so no system font is needed.
"""

from __future__ import annotations

import textwrap
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["FAIL_RED", "Mark", "caption_image", "label_frame"]

Image = NDArray[np.uint8]
#: Colour of the marks and caption lines that name a failure (RGB).
FAIL_RED = (220, 30, 30)
_BAND = (250, 250, 250)
_INK = (20, 20, 20)


@dataclass(frozen=True)
class Mark:
    """A ring drawn around an object in the picture.

    Attributes:
        label: text written beside the ring (e.g. ``failed: far_block``).
        center_px: ring centre (u right, v down) [px].
        radius_px: ring radius [px].
    """

    label: str
    center_px: tuple[float, float]
    radius_px: float


@cache
def _font(size: int) -> Any:
    from PIL import ImageFont

    return ImageFont.load_default(size=size)


def label_frame(frame: Image, text: str, *, size: int | None = None) -> Image:
    """``frame`` with ``text`` written in a dark strip across its top (a new array)."""
    from PIL import Image as PILImage
    from PIL import ImageDraw

    height, width = frame.shape[:2]
    size = size or max(10, height // 30)
    picture = PILImage.fromarray(np.ascontiguousarray(frame))
    draw = ImageDraw.Draw(picture, "RGBA")
    strip = int(size * 1.6)
    draw.rectangle((0, 0, width, strip), fill=(0, 0, 0, 150))
    draw.text((size // 2, (strip - size) // 2), text, fill=(255, 255, 255), font=_font(size))
    return np.asarray(picture, dtype=np.uint8).copy()


def caption_image(image: Image, lines: Sequence[tuple[str, bool]], marks: Sequence[Mark] = ()) -> Image:
    """``image`` with red rings at ``marks`` and a caption band below it, one entry per ``(text, alarm)`` line
    (``alarm`` lines are red); long lines are wrapped to the picture's width. Returns a new, taller array."""
    from PIL import Image as PILImage
    from PIL import ImageDraw

    height, width = image.shape[:2]
    size = max(11, width // 55)
    font = _font(size)
    chars = max(20, int(width / (0.55 * size)))
    wrapped = [(part, alarm) for text, alarm in lines for part in textwrap.wrap(text, chars) or [""]]
    line_h = int(size * 1.35)
    band = line_h * len(wrapped) + size
    picture = PILImage.new("RGB", (width, height + band), _BAND)
    picture.paste(PILImage.fromarray(np.ascontiguousarray(image)), (0, 0))
    draw = ImageDraw.Draw(picture)
    for mark in marks:
        u, v = mark.center_px
        r = mark.radius_px
        draw.ellipse((u - r, v - r, u + r, v + r), outline=FAIL_RED, width=max(3, width // 240))
        tx, ty = min(u + r + 4, width - size * len(mark.label) * 0.6), max(v - r - size - 4, 0)
        box = draw.textbbox((tx, ty), mark.label, font=font)
        draw.rectangle((box[0] - 3, box[1] - 2, box[2] + 3, box[3] + 2), fill=(255, 255, 255))
        draw.text((tx, ty), mark.label, fill=FAIL_RED, font=font)
    y = height + size // 2
    for text, alarm in wrapped:
        draw.text((size // 2, y), text, fill=FAIL_RED if alarm else _INK, font=font)
        y += line_h
    return np.asarray(picture, dtype=np.uint8).copy()
