"""Checks of the browser view in a real headless Chromium: what the page shows, read off a screenshot."""

import json

from browser import HeadlessChromium
from PIL import Image, ImageChops

MODE_RGB = {0: (0x1F, 0x77, 0xB4), 1: (0xFF, 0x7F, 0x0E), 255: (0x8C, 0x8C, 0x8C)}  # view.js COLOURS
PAD, CANVAS = 16, 600  # view.js drawArena: the arena's margin and the canvas size (index.html)


def frozen(browser: HeadlessChromium) -> tuple[dict, dict, dict, Image.Image]:
    """Pause the page, and read (frame, info, arena canvas rectangle, screenshot) of one drawn frame."""
    browser.evaluate("document.getElementById('pause').click()")
    browser.wait_for("bobView.paused")
    frame, info, rect = (
        json.loads(browser.evaluate(f"JSON.stringify({expression})"))
        for expression in ("bobView.frame", "bobView.info", "document.getElementById('arena').getBoundingClientRect()")
    )
    shot = browser.screenshot()
    browser.evaluate("document.getElementById('pause').click()")
    return frame, info, rect, shot


def to_screen(x: float, y: float, arena: float, rect: dict) -> tuple[int, int]:
    """Where the page draws model point (x, y): the canvas (1 px border) maps [-L/2, L/2]^2, y up."""
    scale = (CANVAS - 2 * PAD) / arena
    left, top = rect["left"] + 1 + PAD, rect["top"] + 1 + CANVAS - PAD
    return round(left + (x + arena / 2) * scale), round(top - (y + arena / 2) * scale)


def drawn_buoys(frame: dict, info: dict, rect: dict, shot: Image.Image) -> tuple[int, int]:
    """(buoys whose mode colour is at their centre in the screenshot, buoys checked): every buoy with no
    other buoy within 20 px and no target within 12 px is checked (a neighbour could cover it)."""
    points = [to_screen(x, y, info["arena"], rect) for x, y in frame["agents"]]
    targets = [to_screen(x, y, info["arena"], rect) for x, y in frame["targets"]]

    def far(p: tuple[int, int], others: list[tuple[int, int]], distance: int) -> bool:
        return all(abs(p[0] - q[0]) > distance or abs(p[1] - q[1]) > distance for q in others)

    checked = seen = 0
    for i, (point, mode) in enumerate(zip(points, frame["modes"], strict=True)):
        if not (far(point, points[:i] + points[i + 1 :], 20) and far(point, targets, 12)):
            continue
        checked += 1
        pixel = shot.getpixel(point)
        seen += all(abs(a - b) <= 12 for a, b in zip(pixel, MODE_RGB[mode], strict=True))
    return seen, checked


def changed_pixels(a: Image.Image, b: Image.Image, rect: dict) -> int:
    """Pixels of the arena canvas that differ between two screenshots."""
    left, top = round(rect["left"]), round(rect["top"])
    box = (left, top, left + round(rect["width"]), top + round(rect["height"]))
    diff = ImageChops.difference(a.crop(box), b.crop(box)).convert("L")
    return sum(diff.histogram()[25:])  # grey levels above 24: not just antialiasing noise
