"""Text and a scale bar drawn onto a top-view render (Pillow), for pictures a paper can use.

The MuJoCo render stays the base; ``annotate_top_view`` adds each robot's name beside its
mark, in its palette colour with a white outline, and a metric scale bar in the bottom-left
corner. Pixel positions come from ``sim.scene.cameras.top_view_pixels``, the camera's own mapping.
"""

from __future__ import annotations

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from epso.palette import robot_rgb
from epso.scenario.model import Scenario
from sim.scene.cameras import top_view_pixels

NICE_LENGTHS_M = (0.5, 1, 2, 5, 10, 20, 25, 50, 100, 200, 500, 1000)
SCALE_BAR_FRACTION = 0.2
"""The scale bar is the longest nice length up to this fraction of the image width."""


def scale_bar_length(px_per_m: float, width_px: int) -> float:
    """A round length (m) whose bar is at most SCALE_BAR_FRACTION of the image width."""
    fits = [m for m in NICE_LENGTHS_M if m * px_per_m <= SCALE_BAR_FRACTION * width_px]
    return fits[-1] if fits else NICE_LENGTHS_M[0]


def _font(height_px: int) -> ImageFont.FreeTypeFont:
    """Pillow's bundled font (the same on every machine), sized to the image."""
    return ImageFont.load_default(size=max(10, round(height_px / 40)))


def annotate_top_view(
    image: np.ndarray, scenario: Scenario, poses_xy: np.ndarray, *, labels: bool = True, scale_bar: bool = True
) -> np.ndarray:
    """A copy of the (H, W, 3) top-view ``image`` with robot labels and a scale bar drawn on."""
    h, w = image.shape[:2]
    im = Image.fromarray(np.asarray(image, dtype=np.uint8), mode="RGB")
    draw = ImageDraw.Draw(im)
    font = _font(h)
    corners = top_view_pixels(scenario, np.array([[0.0, 0.0], [1.0, 0.0]]), w, h)
    px_per_m = float(corners[1, 0] - corners[0, 0])
    if labels:
        offset = max(6.0, 1.6 * scenario.robot.radius * px_per_m, 0.012 * max(scenario.world.width,
                                                                               scenario.world.height) * px_per_m)
        pixels = top_view_pixels(scenario, poses_xy, w, h)
        for i, (robot, (col, row)) in enumerate(zip(scenario.robots, pixels, strict=True)):
            _label(draw, font, robot.name, robot_rgb(i), col, row, offset, w)
    if scale_bar:
        _scale_bar(draw, font, px_per_m, w, h)
    return np.asarray(im)


def _label(draw: ImageDraw.ImageDraw, font: ImageFont.FreeTypeFont, text: str, rgb: tuple[int, int, int],
           col: float, row: float, offset: float, width: int) -> None:  # fmt: skip
    """``text`` up and right of (col, row); left of it where it would run off the right edge,
    below it where it would run off the top."""
    right = col + offset + draw.textlength(text, font=font) <= width
    above = row - offset - font.size >= 0
    x = col + offset if right else col - offset
    y = row - offset if above else row + offset + font.size
    draw.text((x, y), text, fill=rgb, font=font, anchor=("l" if right else "r") + "d",
              stroke_width=max(1, font.size // 8), stroke_fill=(255, 255, 255))  # fmt: skip


def _scale_bar(draw: ImageDraw.ImageDraw, font: ImageFont.FreeTypeFont, px_per_m: float, w: int, h: int) -> None:
    """A black bar with end ticks and its length, on a white box in the bottom-left corner."""
    metres = scale_bar_length(px_per_m, w)
    length = metres * px_per_m
    pad = max(4, font.size // 2)
    x0, y0 = 2 * pad, h - 2 * pad
    label = f"{metres:g} m"
    tw = draw.textlength(label, font=font)
    draw.rectangle((x0 - pad, y0 - font.size - 2 * pad, x0 + max(length, tw) + pad, y0 + pad), fill=(255, 255, 255))
    thick = max(2, font.size // 6)
    draw.rectangle((x0, y0 - thick, x0 + length, y0), fill=(0, 0, 0))
    for x in (x0, x0 + length):
        draw.rectangle((x - thick // 2, y0 - 3 * thick, x + thick // 2, y0), fill=(0, 0, 0))
    draw.text((x0, y0 - 3 * thick - 2), label, fill=(0, 0, 0), font=font, anchor="ld")
