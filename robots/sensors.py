"""Robot sensors: infrared-like proximity rays and a floor camera for line following.

Proximity: each ray starts at the robot's centre and is cast ``radius + max_range`` out, so an
obstacle already pressing into the body is still seen. ``distance`` is measured from the body
surface, clipped to [0, max_range]. The reading is on the e-puck's "higher is closer" scale::

    reading = 100 · (max_range − d) / (max_range − touch_distance)

so it is 0 at ``max_range`` or beyond, 100 at ``touch_distance``, and over 100 (at most
100 · max_range / (max_range − touch_distance)) only when an obstacle is closer than
``touch_distance``: touching. ``reading > 100`` is the collision test of seed 003.

LineCamera: a downward-looking camera whose ground footprint is a rectangle ahead of the
robot, from ``near`` to ``far`` metres ahead and ``width`` metres across. Image row 0 is the
far edge and the last row the near edge (like a forward camera tilted at the floor); column 0
is the robot's left. The floor is white and floor lines are dark.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pymunk

from controllers.errors import ConfigError
from robots.drive import DifferentialDriveRobot
from robots.world import SENSOR_CATEGORY

# Approximate orientations of the e-puck's ps0..ps7 (Webots model), degrees counter-clockwise
# from the heading: ps0/ps7 front right/left, ps2/ps5 sides, ps3/ps4 rear.
EPUCK_SENSOR_ANGLES_DEG: tuple[float, ...] = (-17.0, -48.0, -90.0, -150.0, 150.0, 90.0, 48.0, 17.0)


@dataclass(frozen=True)
class ProximityConfig:
    """Ray angles (degrees from the heading, counter-clockwise), range and reading scale (m)."""

    angles_deg: tuple[float, ...] = EPUCK_SENSOR_ANGLES_DEG
    max_range: float = 0.1
    touch_distance: float = 0.002
    noise_std: float = 0.0

    def __post_init__(self) -> None:
        if len(self.angles_deg) < 1:
            raise ConfigError("angles_deg", "need at least one ray")
        if not self.max_range > 0:
            raise ConfigError("max_range", f"must be > 0 m, got {self.max_range}")
        if not 0 <= self.touch_distance < self.max_range:
            raise ConfigError("touch_distance", f"must be in [0, max_range), got {self.touch_distance}")
        if not self.noise_std >= 0:
            raise ConfigError("noise_std", f"must be >= 0, got {self.noise_std}")


# The e-puck's eight sensors. The real IR sees a few centimetres; 0.1 m gives a policy driving
# at 0.13 m/s most of a second of warning.
EPUCK_PROXIMITY = ProximityConfig()


@dataclass(frozen=True)
class ProximityScan:
    """One scan: surface ``distances`` (m, ``max_range`` when nothing is seen) and ``readings``."""

    distances: np.ndarray
    readings: np.ndarray

    @property
    def touching(self) -> bool:
        """True when any reading is over 100."""
        return bool(np.any(self.readings > 100.0))


class ProximitySensors:
    """A ring of rays around a ``DifferentialDriveRobot``, read with ``read()``."""

    def __init__(self, robot: DifferentialDriveRobot, config: ProximityConfig = EPUCK_PROXIMITY) -> None:
        self.robot = robot
        self.config = config
        self.angles = np.radians(np.asarray(config.angles_deg, dtype=float))
        # Skip the robot's own shape (its group) and anything in the sensor category.
        self.filter = pymunk.ShapeFilter(group=robot.group, mask=pymunk.ShapeFilter.ALL_MASKS() ^ SENSOR_CATEGORY)

    def distances(self) -> np.ndarray:
        """Distance from the body surface to the first solid shape along each ray, m."""
        space = self.robot.world.space
        x, y, heading = self.robot.pose
        radius = self.robot.params.radius
        reach = radius + self.config.max_range
        out = np.full(len(self.angles), self.config.max_range)
        for i, angle in enumerate(self.angles):
            a = heading + angle
            end = (x + reach * math.cos(a), y + reach * math.sin(a))
            hit = space.segment_query_first((x, y), end, 0.0, self.filter)
            if hit is not None and hit.shape.sensor:
                hit = self._first_solid(space, (x, y), end)
            if hit is not None:
                out[i] = min(max(hit.alpha * reach - radius, 0.0), self.config.max_range)
        return out

    def _first_solid(
        self, space: pymunk.Space, start: tuple[float, float], end: tuple[float, float]
    ) -> pymunk.SegmentQueryInfo | None:
        # A sensor shape outside SENSOR_CATEGORY got in the way: fall back to all hits.
        hits = [h for h in space.segment_query(start, end, 0.0, self.filter) if not h.shape.sensor]
        return min(hits, key=lambda h: h.alpha) if hits else None

    def read(self, rng: np.random.Generator | None = None) -> ProximityScan:
        """Distances and readings; Gaussian reading noise of ``noise_std`` when an ``rng`` is given."""
        d = self.distances()
        readings = distance_to_reading(d, self.config)
        if rng is not None and self.config.noise_std > 0:
            readings = np.maximum(readings + rng.normal(0.0, self.config.noise_std, readings.shape), 0.0)
        return ProximityScan(d, readings)


def distance_to_reading(distances: np.ndarray | Sequence[float], config: ProximityConfig) -> np.ndarray:
    """The documented linear map from surface distance (m) to reading; > 100 only when touching."""
    d = np.clip(np.asarray(distances, dtype=float), 0.0, config.max_range)
    return 100.0 * (config.max_range - d) / (config.max_range - config.touch_distance)


def discretise_proximity(readings: np.ndarray | Sequence[float]) -> np.ndarray:
    """Seed 003's four levels: 0–25 → 25, 26–50 → 50, 51–75 → 75, 76+ → 100 (ints).

    As the table is written, a reading of 0 (nothing in range) still maps to 25. Non-integer
    readings go to the level whose upper bound they do not exceed (25.5 → 50). Readings over
    100 map to 100, so test ``reading > 100`` for collisions on the raw readings.
    """
    r = np.asarray(readings, dtype=float)
    return np.select([r <= 25.0, r <= 50.0, r <= 75.0], [25, 50, 75], 100).astype(np.int64)


@dataclass(frozen=True)
class LineCameraConfig:
    """Image size (pixels), ground footprint (m, ahead of the robot centre), grey levels, noise."""

    width_px: int = 64
    height_px: int = 48
    near: float = 0.05
    far: float = 0.35
    width: float = 0.3
    floor_value: int = 255
    line_value: int = 30
    noise_std: float = 0.0

    def __post_init__(self) -> None:
        for key in ("width_px", "height_px"):
            value = getattr(self, key)
            if int(value) != value or value < 1:
                raise ConfigError(key, f"must be an integer >= 1, got {value}")
        if not self.far > self.near:
            raise ConfigError("far", f"must be beyond near ({self.near} m), got {self.far}")
        if not self.width > 0:
            raise ConfigError("width", f"must be > 0 m, got {self.width}")
        for key in ("floor_value", "line_value"):
            if not 0 <= getattr(self, key) <= 255:
                raise ConfigError(key, f"must be in [0, 255], got {getattr(self, key)}")
        if not self.noise_std >= 0:
            raise ConfigError("noise_std", f"must be >= 0, got {self.noise_std}")


# Footprints sized to each robot: about four e-puck lengths ahead, and for the Pioneer one
# that starts beyond its 0.25 m body radius.
EPUCK_CAMERA = LineCameraConfig()
P3DX_CAMERA = LineCameraConfig(near=0.3, far=0.9, width=0.8)


class LineCamera:
    """Renders the floor under ``LineCameraConfig``'s footprint as a uint8 (height, width) image.

    A pixel is dark when its centre, taken to the world (pixel grid → robot frame → world), is
    within half a line width of a floor-line segment. Only segments whose bounding boxes meet
    the footprint's are considered, and they are moved into the robot frame rather than moving
    every pixel out of it.

    ``render`` solves that test per image row: a line segment widened by its half width (a
    capsule) cuts each row in one interval, found in closed form, so the cost is rows × segments
    plus one pass over the pixels. ``render_per_pixel`` is the direct per-pixel distance test;
    it gives the same image (up to pixels exactly on an edge) and is kept as the reference.
    """

    def __init__(self, robot: DifferentialDriveRobot, config: LineCameraConfig | None = None) -> None:
        self.robot = robot
        self.config = config or LineCameraConfig()
        c = self.config
        # Pixel centres in the robot frame: forward distance per row, leftward offset per column.
        self._ahead = c.far - (np.arange(c.height_px) + 0.5) / c.height_px * (c.far - c.near)
        self._left = c.width / 2.0 - (np.arange(c.width_px) + 0.5) / c.width_px * c.width
        self._corners = np.array(
            [[c.near, c.width / 2], [c.near, -c.width / 2], [c.far, c.width / 2], [c.far, -c.width / 2]]
        )
        self._row_base = (np.arange(c.height_px) * (c.width_px + 1))[:, None]

    def footprint(self) -> np.ndarray:
        """The footprint's corners in the world (4, 2): near-left, near-right, far-left, far-right."""
        x, y, h = self.robot.pose
        cos_h, sin_h = math.cos(h), math.sin(h)
        fx = self._corners[:, 0] * cos_h - self._corners[:, 1] * sin_h + x
        fy = self._corners[:, 0] * sin_h + self._corners[:, 1] * cos_h + y
        return np.column_stack([fx, fy])

    def render(self, rng: np.random.Generator | None = None) -> np.ndarray:
        """The current image; Gaussian pixel noise of ``noise_std`` when an ``rng`` is given."""
        segs = self._nearby_segments()
        mask = None if segs is None else self._mask_by_rows(*segs)
        return self._paint(mask, rng)

    def render_per_pixel(self, rng: np.random.Generator | None = None) -> np.ndarray:
        """The same image by the direct per-pixel point-to-segment distance test (slower)."""
        segs = self._nearby_segments()
        mask = None if segs is None else self._mask_by_pixels(*segs)
        return self._paint(mask, rng)

    def _paint(self, mask: np.ndarray | None, rng: np.random.Generator | None) -> np.ndarray:
        c = self.config
        image = np.full((c.height_px, c.width_px), c.floor_value, dtype=np.uint8)
        if mask is not None:
            image[mask] = c.line_value
        if rng is not None and c.noise_std > 0:
            noisy = image + rng.normal(0.0, c.noise_std, image.shape)
            image = np.clip(np.rint(noisy), 0, 255).astype(np.uint8)
        return image

    def _nearby_segments(self) -> tuple[np.ndarray, ...] | None:
        """Segments meeting the footprint's bounding box, in the robot frame: a_f, a_l, b_f, b_l, half width."""
        segs = self.robot.world.floor_segments()
        if len(segs.start) == 0:
            return None
        x, y, h = self.robot.pose
        foot = self.footprint()
        lo, hi = foot.min(axis=0), foot.max(axis=0)
        near = (segs.lo[:, 0] <= hi[0]) & (segs.hi[:, 0] >= lo[0]) & (segs.lo[:, 1] <= hi[1]) & (segs.hi[:, 1] >= lo[1])
        idx = np.flatnonzero(near)
        if len(idx) == 0:
            return None
        cos_h, sin_h = math.cos(h), math.sin(h)
        ax, ay = segs.start[idx, 0] - x, segs.start[idx, 1] - y
        bx, by = segs.end[idx, 0] - x, segs.end[idx, 1] - y
        return (
            ax * cos_h + ay * sin_h,
            -ax * sin_h + ay * cos_h,
            bx * cos_h + by * sin_h,
            -bx * sin_h + by * cos_h,
            segs.half_width[idx],
        )

    def _mask_by_pixels(
        self, a_f: np.ndarray, a_l: np.ndarray, b_f: np.ndarray, b_l: np.ndarray, hw: np.ndarray
    ) -> np.ndarray:
        c = self.config
        pf = np.repeat(self._ahead, c.width_px)[:, None]
        pl = np.tile(self._left, c.height_px)[:, None]
        dx, dy = b_f - a_f, b_l - a_l
        len2 = np.maximum(dx * dx + dy * dy, 1e-18)
        rx, ry = pf - a_f, pl - a_l
        t = np.clip((rx * dx + ry * dy) / len2, 0.0, 1.0)
        ex, ey = rx - t * dx, ry - t * dy
        inside = np.any(ex * ex + ey * ey < hw * hw, axis=1)
        return inside.reshape(c.height_px, c.width_px)

    def _mask_by_rows(
        self, a_f: np.ndarray, a_l: np.ndarray, b_f: np.ndarray, b_l: np.ndarray, hw: np.ndarray
    ) -> np.ndarray:
        c = self.config
        lo, hi = _capsule_row_intervals(self._ahead[:, None], a_f, a_l, b_f, b_l, hw)
        # Lateral interval [lo, hi] -> the columns whose centres lie inside it (column 0 is leftmost).
        scale = c.width_px / c.width
        first = np.ceil(np.clip((c.width / 2 - hi) * scale - 0.5, -1.0, c.width_px)).astype(np.int64)
        last = np.floor(np.clip((c.width / 2 - lo) * scale - 0.5, -1.0, c.width_px)).astype(np.int64)
        first = np.maximum(first, 0)
        last = np.minimum(last, c.width_px - 1)
        ok = (lo <= hi) & (first <= last)
        # Mark each run with +1 at its start and −1 past its end, then a running sum per row.
        starts = (self._row_base + first)[ok]
        stops = (self._row_base + last + 1)[ok]
        size = c.height_px * (c.width_px + 1)
        marks = np.bincount(starts, minlength=size) - np.bincount(stops, minlength=size)
        runs = np.cumsum(marks.reshape(c.height_px, c.width_px + 1), axis=1)
        return runs[:, : c.width_px] > 0


def _solve_linear(k: np.ndarray, p: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The x interval where p <= k·x <= q (k broadcast against p, q); (inf, −inf) when empty."""
    flat = np.abs(k) < 1e-12
    safe = np.where(flat, 1.0, k)
    x0, x1 = p / safe, q / safe
    lo, hi = np.minimum(x0, x1), np.maximum(x0, x1)
    holds = (p <= 0) & (q >= 0)
    lo = np.where(flat, np.where(holds, -np.inf, np.inf), lo)
    hi = np.where(flat, np.where(holds, np.inf, -np.inf), hi)
    return lo, hi


def _capsule_row_intervals(
    f: np.ndarray, a_f: np.ndarray, a_l: np.ndarray, b_f: np.ndarray, b_l: np.ndarray, hw: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """For rows at forward distance ``f`` (H, 1) and segments (S,), the lateral interval of each
    row inside each capsule (segment widened by ``hw``), as (H, S) lo and hi; lo > hi when empty.

    A capsule is convex, so its cut is one interval: the union of the cuts of its two end
    discs and of its rectangular middle.
    """
    lo = np.full(np.broadcast_shapes(f.shape, a_f.shape), np.inf)
    hi = np.full_like(lo, -np.inf)
    for cf, cl in ((a_f, a_l), (b_f, b_l)):
        r2 = hw * hw - (f - cf) ** 2
        half = np.sqrt(np.maximum(r2, 0.0))
        ok = r2 >= 0
        lo = np.where(ok, np.minimum(lo, cl - half), lo)
        hi = np.where(ok, np.maximum(hi, cl + half), hi)
    dx, dy = b_f - a_f, b_l - a_l
    length = np.hypot(dx, dy)
    safe = np.maximum(length, 1e-18)
    uf, ul = dx / safe, dy / safe
    df = f - a_f
    # With x the lateral offset from the segment start: 0 <= along <= length, |across| <= hw.
    lo1, hi1 = _solve_linear(ul, -df * uf, length - df * uf)
    lo2, hi2 = _solve_linear(uf, df * ul - hw, df * ul + hw)
    band_lo, band_hi = np.maximum(lo1, lo2) + a_l, np.minimum(hi1, hi2) + a_l
    ok = (band_lo <= band_hi) & (length > 1e-12)
    lo = np.where(ok, np.minimum(lo, band_lo), lo)
    hi = np.where(ok, np.maximum(hi, band_hi), hi)
    return lo, hi
