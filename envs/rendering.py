"""Pictures of the damper state, drawn with numpy alone (no display or plotting library needed).

Left: the frame, the mass displaced by x (the full travel drawn is +-2 mm), the two friction
pads shaded by the normal force F_N, and a bar of F_N from 0 to 200 N. Right: the live
friction-force / displacement loop (its area is the energy dissipated per cycle, Eq. 11) over
the recent history, on axes labelled in mm and N (+-2 mm, +-100 N at the ends). Every frame
states the simulated time, x and F_N, and the playback rate: one frame is drawn per control
step, so a video written at the env's ``render_fps`` (30) plays ``control_rate / render_fps``
times slower than real time (about 67x at the default 2 kHz), as the bottom line says.
"""

from __future__ import annotations

from collections import deque
from typing import Any

import numpy as np

from .core.layout import S_FF, S_FN, S_TIME, S_X

WIDTH, HEIGHT = 480, 240
HISTORY = 400  # control steps kept for the loop
X_RANGE = 2.0e-3  # m, half-width of the loop's x axis and of the mass travel
F_RANGE = 100.0  # N, half-height of the loop's force axis
FN_FULL = 200.0  # N, normal force drawn fully saturated

_BG = np.array([255, 255, 255], np.uint8)
_FRAME = np.array([90, 90, 90], np.uint8)
_MASS = np.array([70, 110, 180], np.uint8)
_AXIS = np.array([160, 160, 160], np.uint8)
_LOOP = np.array([200, 60, 40], np.uint8)
_TEXT = np.array([30, 30, 30], np.uint8)
#: Frames per second assumed for the playback note (the env's ``metadata["render_fps"]``).
PLAYBACK_FPS = 30

#: A 5x7 pixel font (rows top to bottom, bit 4 = left column) for the labels.
_FONT: dict[str, tuple[int, ...]] = {
    "0": (0b01110, 0b10001, 0b10011, 0b10101, 0b11001, 0b10001, 0b01110),
    "1": (0b00100, 0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110),
    "2": (0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0b01000, 0b11111),
    "3": (0b11111, 0b00010, 0b00100, 0b00010, 0b00001, 0b10001, 0b01110),
    "4": (0b00010, 0b00110, 0b01010, 0b10010, 0b11111, 0b00010, 0b00010),
    "5": (0b11111, 0b10000, 0b11110, 0b00001, 0b00001, 0b10001, 0b01110),
    "6": (0b00110, 0b01000, 0b10000, 0b11110, 0b10001, 0b10001, 0b01110),
    "7": (0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b01000, 0b01000),
    "8": (0b01110, 0b10001, 0b10001, 0b01110, 0b10001, 0b10001, 0b01110),
    "9": (0b01110, 0b10001, 0b10001, 0b01111, 0b00001, 0b00010, 0b01100),
    "+": (0b00000, 0b00100, 0b00100, 0b11111, 0b00100, 0b00100, 0b00000),
    "-": (0b00000, 0b00000, 0b00000, 0b11111, 0b00000, 0b00000, 0b00000),
    ".": (0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b01100, 0b01100),
    ",": (0b00000, 0b00000, 0b00000, 0b00000, 0b01100, 0b00100, 0b01000),
    "=": (0b00000, 0b00000, 0b11111, 0b00000, 0b11111, 0b00000, 0b00000),
    "(": (0b00010, 0b00100, 0b01000, 0b01000, 0b01000, 0b00100, 0b00010),
    ")": (0b01000, 0b00100, 0b00010, 0b00010, 0b00010, 0b00100, 0b01000),
    "/": (0b00000, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0b00000),
    ":": (0b00000, 0b01100, 0b01100, 0b00000, 0b01100, 0b01100, 0b00000),
    ";": (0b00000, 0b01100, 0b01100, 0b00000, 0b01100, 0b00100, 0b01000),
    "%": (0b11000, 0b11001, 0b00010, 0b00100, 0b01000, 0b10011, 0b00011),
    "F": (0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b10000),
    "N": (0b10001, 0b10001, 0b11001, 0b10101, 0b10011, 0b10001, 0b10001),
    "V": (0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01010, 0b00100),
    "a": (0b00000, 0b00000, 0b01110, 0b00001, 0b01111, 0b10001, 0b01111),
    "b": (0b10000, 0b10000, 0b10110, 0b11001, 0b10001, 0b10001, 0b11110),
    "c": (0b00000, 0b00000, 0b01110, 0b10000, 0b10000, 0b10001, 0b01110),
    "d": (0b00001, 0b00001, 0b01101, 0b10011, 0b10001, 0b10001, 0b01111),
    "e": (0b00000, 0b00000, 0b01110, 0b10001, 0b11111, 0b10000, 0b01110),
    "f": (0b00110, 0b01001, 0b01000, 0b11100, 0b01000, 0b01000, 0b01000),
    "g": (0b00000, 0b01111, 0b10001, 0b10001, 0b01111, 0b00001, 0b01110),
    "h": (0b10000, 0b10000, 0b10110, 0b11001, 0b10001, 0b10001, 0b10001),
    "i": (0b00100, 0b00000, 0b01100, 0b00100, 0b00100, 0b00100, 0b01110),
    "k": (0b10000, 0b10000, 0b10010, 0b10100, 0b11000, 0b10100, 0b10010),
    "l": (0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110),
    "m": (0b00000, 0b00000, 0b11010, 0b10101, 0b10101, 0b10001, 0b10001),
    "n": (0b00000, 0b00000, 0b10110, 0b11001, 0b10001, 0b10001, 0b10001),
    "o": (0b00000, 0b00000, 0b01110, 0b10001, 0b10001, 0b10001, 0b01110),
    "p": (0b00000, 0b00000, 0b11110, 0b10001, 0b11110, 0b10000, 0b10000),
    "r": (0b00000, 0b00000, 0b10110, 0b11001, 0b10000, 0b10000, 0b10000),
    "s": (0b00000, 0b00000, 0b01111, 0b10000, 0b01110, 0b00001, 0b11110),
    "t": (0b01000, 0b01000, 0b11100, 0b01000, 0b01000, 0b01001, 0b00110),
    "u": (0b00000, 0b00000, 0b10001, 0b10001, 0b10001, 0b10011, 0b01101),
    "v": (0b00000, 0b00000, 0b10001, 0b10001, 0b10001, 0b01010, 0b00100),
    "w": (0b00000, 0b00000, 0b10001, 0b10001, 0b10101, 0b10101, 0b01010),
    "x": (0b00000, 0b00000, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001),
    "y": (0b00000, 0b00000, 0b10001, 0b10001, 0b01111, 0b00001, 0b01110),
}
_ADVANCE = 6  # px per character


def text_width(text: str) -> int:
    """Width in pixels of ``text`` as :func:`draw_text` draws it."""
    return _ADVANCE * len(text.replace("_", ""))


def draw_text(img: np.ndarray, x: int, y: int, text: str, color: np.ndarray = _TEXT) -> None:
    """Draw ``text`` with its top-left corner at (x, y); ``_`` starts a subscript (drawn 3 px lower)
    that runs to the next space or parenthesis; characters without a glyph are left blank."""
    sub = False
    for ch in text:
        if ch == "_":
            sub = True
            continue
        if ch in " ()":
            sub = False
        rows = _FONT.get(ch)
        if rows is not None:
            for r, bits in enumerate(rows):
                yy = y + r + (3 if sub else 0)
                if not 0 <= yy < img.shape[0]:
                    continue
                for c in range(5):
                    xx = x + c
                    if bits >> (4 - c) & 1 and 0 <= xx < img.shape[1]:
                        img[yy, xx] = color
        x += _ADVANCE


def _rect(img: np.ndarray, x0: int, y0: int, x1: int, y1: int, color: np.ndarray) -> None:
    x0, x1 = sorted((max(0, x0), min(img.shape[1], x1)))
    y0, y1 = sorted((max(0, y0), min(img.shape[0], y1)))
    img[y0:y1, x0:x1] = color


class DamperRenderer:
    """Keeps a short history and draws RGB frames of shape (HEIGHT, WIDTH, 3), uint8."""

    def __init__(self) -> None:
        self.history: deque[tuple[float, float]] = deque(maxlen=HISTORY)
        self._figure: Any = None

    def clear(self) -> None:
        self.history.clear()

    def record(self, env: Any) -> None:
        s = env._s
        self.history.append((float(s[S_X]), float(s[S_FF])))

    def draw(self, env: Any) -> np.ndarray:
        img = np.empty((HEIGHT, WIDTH, 3), np.uint8)
        img[:] = _BG
        s = env._s
        x = float(s[S_X]) if s.size else 0.0
        fn = max(float(s[S_FN]), 0.0) if s.size else 0.0
        t = float(s[S_TIME]) if s.size else 0.0
        self._labels(img, env, t, x, fn)
        # device panel
        cx, cy = WIDTH // 4, HEIGHT // 2
        _rect(img, 10, cy - 90, 20, cy + 90, _FRAME)
        _rect(img, WIDTH // 2 - 20, cy - 90, WIDTH // 2 - 10, cy + 90, _FRAME)
        dx = int(round(np.clip(x / X_RANGE, -1.0, 1.0) * (WIDTH // 4 - 50)))
        _rect(img, cx + dx - 30, cy - 25, cx + dx + 30, cy + 25, _MASS)
        shade = int(255 - 200 * min(fn / FN_FULL, 1.0))
        pad = np.array([255, shade, shade], np.uint8)
        _rect(img, cx - 40, cy - 45, cx + 40, cy - 25, pad)
        _rect(img, cx - 40, cy + 25, cx + 40, cy + 45, pad)
        bar = int(min(fn / FN_FULL, 1.0) * 80)
        _rect(img, cx - 40, cy + 70, cx - 40 + bar, cy + 78, _LOOP)
        # loop panel
        ox, oy, half_w, half_h = 3 * WIDTH // 4, HEIGHT // 2, WIDTH // 4 - 15, HEIGHT // 2 - 15
        _rect(img, ox - half_w, oy, ox + half_w, oy + 1, _AXIS)
        _rect(img, ox, oy - half_h, ox + 1, oy + half_h, _AXIS)
        if self.history:
            pts = np.asarray(self.history)
            px = ox + np.clip(pts[:, 0] / X_RANGE, -1, 1) * half_w
            py = oy - np.clip(pts[:, 1] / F_RANGE, -1, 1) * half_h
            # join consecutive points with short segments
            if len(pts) > 1:
                frac = np.linspace(0.0, 1.0, 8)[None, :]
                px = (px[:-1, None] * (1 - frac) + px[1:, None] * frac).ravel()
                py = (py[:-1, None] * (1 - frac) + py[1:, None] * frac).ravel()
            ix = np.clip(px.astype(int), 0, WIDTH - 2)
            iy = np.clip(py.astype(int), 0, HEIGHT - 2)
            for ddx in (0, 1):
                for ddy in (0, 1):
                    img[iy + ddy, ix + ddx] = _LOOP
        return img

    def _labels(self, img: np.ndarray, env: Any, t: float, x: float, fn: float) -> None:
        """Time, x and F_N on top, axis names and ranges, the playback rate at the bottom."""
        draw_text(img, 4, 3, f"t = {t:.4f} s   x = {x * 1e3:+.3f} mm   F_N = {fn:.1f} N")
        cx, cy = WIDTH // 4, HEIGHT // 2
        draw_text(img, cx - 40, cy + 57, "F_N")
        draw_text(img, cx - 40, cy + 82, "0")
        draw_text(img, cx + 40 - text_width("200 N"), cy + 82, "200 N")
        draw_text(img, cx - text_width("x: +-2 mm") // 2, cy - 62, "x: +-2 mm")
        ox, oy, half_w, half_h = 3 * WIDTH // 4, HEIGHT // 2, WIDTH // 4 - 15, HEIGHT // 2 - 15
        draw_text(img, ox + half_w - text_width("x (mm)"), oy + 4, "x (mm)")
        draw_text(img, ox - half_w, oy + 4, f"-{X_RANGE * 1e3:g}")
        draw_text(img, ox + half_w - text_width(f"+{X_RANGE * 1e3:g}"), oy - 12, f"+{X_RANGE * 1e3:g}")
        draw_text(img, ox + 4, oy - half_h + 2, f"F_f (N)  +{F_RANGE:g}")
        draw_text(img, ox + 4, oy + half_h - 9, f"-{F_RANGE:g}")
        scenario = getattr(env, "scenario", None)
        rate = float(getattr(scenario, "control_rate", 0.0) or 0.0)
        if rate > 0:
            note = f"1 frame/control step ({1e3 / rate:.2f} ms); {PLAYBACK_FPS} fps = {rate / PLAYBACK_FPS:.0f}x slow motion"
            draw_text(img, 4, HEIGHT - 10, note)

    def show(self, frame: np.ndarray) -> None:
        try:
            import matplotlib.pyplot as plt
        except ImportError as exc:  # pragma: no cover - depends on the install
            from gymnasium.error import DependencyNotInstalled

            raise DependencyNotInstalled(
                'render_mode="human" needs matplotlib: pip install "frictiongym[plot]"'
            ) from exc
        if self._figure is None:
            plt.ion()
            self._figure = plt.figure("frictiongym")
            self._image = self._figure.gca().imshow(frame)
            self._figure.gca().axis("off")
        else:
            self._image.set_data(frame)
        self._figure.canvas.draw_idle()
        plt.pause(0.001)

    def close(self) -> None:
        if self._figure is not None:
            import matplotlib.pyplot as plt

            plt.close(self._figure)
            self._figure = None
