"""Seed 002's line perception and its state and action maps.

Pipeline (``line_offset``): keep the lower ``roi_fraction`` of the image (the floor nearest the
robot), convert BGR to grayscale, Gaussian-blur 5×5, binarise with an inverted threshold so
the dark line turns white (fixed ``threshold`` or Otsu), then take the centroid column
cx = m10/m00 from the image moments. The offset is

    offset = (cx − (W − 1)/2) / ((W − 1)/2)  in [−1, 1],

−1 with the line on the image's left edge, +1 on its right edge (the robot's right side),
0 centred. With less than ``min_area`` white pixels the line is lost and the offset is None.

Sign conventions: the seed's action map gives left = base − turn·p, right = base + turn·p,
so p > 0 (high action indices) turns the robot counter-clockwise, to its left, and p < 0
(low indices) to its right. A positive offset (line to the right) is therefore corrected by
an action below the middle one; ``correcting_action`` is that proportional choice.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from controllers.errors import ConfigError


@dataclass(frozen=True)
class PerceptionConfig:
    """ROI share of the image height, blur kernel, threshold (0–255) or Otsu, and the lost-line area (pixels)."""

    roi_fraction: float = 0.5
    blur_kernel: int = 5
    threshold: int = 100
    otsu: bool = False
    min_area: float = 20.0

    def __post_init__(self) -> None:
        if not 0 < self.roi_fraction <= 1:
            raise ConfigError("roi_fraction", f"must be in (0, 1], got {self.roi_fraction}")
        if int(self.blur_kernel) != self.blur_kernel or self.blur_kernel < 1 or self.blur_kernel % 2 == 0:
            raise ConfigError("blur_kernel", f"must be an odd integer >= 1, got {self.blur_kernel}")
        if not 0 <= self.threshold <= 255:
            raise ConfigError("threshold", f"must be in [0, 255], got {self.threshold}")
        if not self.min_area >= 0:
            raise ConfigError("min_area", f"must be >= 0 pixels, got {self.min_area}")


def binarise(image: np.ndarray, config: PerceptionConfig | None = None) -> np.ndarray:
    """The ROI of ``image`` (grayscale or BGR uint8) as a 0/255 mask where the line is 255."""
    c = config or PerceptionConfig()
    if image.ndim == 3:
        image = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
    elif image.ndim != 2:
        raise ValueError(f"expected an (H, W) or (H, W, 3) image, got shape {image.shape}")
    height = image.shape[0]
    top = height - max(int(round(height * c.roi_fraction)), 1)
    roi = np.ascontiguousarray(image[top:], dtype=np.uint8)
    k = int(c.blur_kernel)
    blurred = cv2.GaussianBlur(roi, (k, k), 0) if k > 1 else roi
    flags = cv2.THRESH_BINARY_INV | (cv2.THRESH_OTSU if c.otsu else 0)
    _, mask = cv2.threshold(blurred, float(c.threshold), 255, flags)
    return mask


def line_offset(image: np.ndarray, config: PerceptionConfig | None = None) -> float | None:
    """The line's normalised horizontal offset in [−1, 1], or None when the line is lost."""
    c = config or PerceptionConfig()
    mask = binarise(image, c)
    m = cv2.moments(mask, binaryImage=True)
    if m["m00"] < max(c.min_area, 1e-9):
        return None
    half = (mask.shape[1] - 1) / 2.0
    if half == 0:
        return 0.0
    return float(np.clip((m["m10"] / m["m00"] - half) / half, -1.0, 1.0))


def check_table_size(key: str, value: int) -> int:
    """``num_states``/``num_actions`` must be odd integers >= 3 (the seed used 3, 5, 7, 9)."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 3 or value % 2 == 0:
        raise ConfigError(key, f"must be an odd integer >= 3, got {value!r}")
    return int(value)


def offset_to_state(offset: float | None, num_states: int) -> int:
    """``int((offset + 1) / (2 / num_states))`` clipped to [0, num_states − 1]; a lost line is ``num_states``."""
    n = check_table_size("num_states", num_states)
    if offset is None:
        return n
    return min(max(int((offset + 1.0) / (2.0 / n)), 0), n - 1)


def action_proportion(action: int, num_actions: int) -> float:
    """``p = action / (num_actions − 1) · 2 − 1``: −1 for action 0, 0 for the middle one, +1 for the last."""
    n = check_table_size("num_actions", num_actions)
    if isinstance(action, bool) or not isinstance(action, int | np.integer) or not 0 <= action < n:
        raise ValueError(f"action must be an integer in [0, {n}), got {action!r}")
    return action / (n - 1) * 2.0 - 1.0


def action_to_wheel_speeds(action: int, num_actions: int, base: float, turn: float) -> tuple[float, float]:
    """(left, right) wheel speeds: ``base − turn·p``, ``base + turn·p`` (units of ``base``, e.g. rad/s)."""
    p = action_proportion(action, num_actions)
    return base - turn * p, base + turn * p


def correcting_action(offset: float | None, num_actions: int) -> int:
    """The action whose p is closest to −offset: steers towards the line (the middle one when lost)."""
    n = check_table_size("num_actions", num_actions)
    if offset is None:
        return n // 2
    return int(round((1.0 - float(np.clip(offset, -1.0, 1.0))) / 2.0 * (n - 1)))
