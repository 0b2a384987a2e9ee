"""Closed floor-line tracks for the line follower (seed 002): circle, oval and figure eight.

A track is a closed polyline in metres, sampled every ``spacing`` metres, with point 0 at the
start. It is travelled counter-clockwise where that means anything; its start pose sits on
the line facing along it, and a short start line across it there stands in for the seed's lap
sensor. Arc length ``s`` runs from 0 at the start to ``length``.

The figure eight is two round lobes joined by two straights that cross at the origin at about
84°: the crossing is kept on purpose, since intersections are a known weakness of the seed's
perception. Near the crossing the closest point of the line is ambiguous; pass a ``hint``
(the previous arc position) to ``arc_position`` to follow the branch being travelled.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from controllers.errors import ConfigError
from robots.world import World

TRACK_NAMES: tuple[str, ...] = ("circle", "oval", "eight")


class Track:
    """A closed polyline track: ``points`` (N, 2) m, point 0 at the start; line ``width`` m."""

    def __init__(
        self, name: str, points: np.ndarray, width: float, start_line_half_length: float | None = None
    ) -> None:
        pts = np.asarray(points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 3:
            raise ConfigError("points", f"a track needs an (N >= 3, 2) array, got shape {pts.shape}")
        if not width > 0:
            raise ConfigError("width", f"must be > 0 m, got {width}")
        self.name = name
        self.points = pts
        self.width = float(width)
        self.start_line_half_length = float(start_line_half_length or 2.0 * width)
        self.seg_start = pts
        self.seg_end = np.roll(pts, -1, axis=0)
        d = self.seg_end - self.seg_start
        self.seg_length = np.hypot(d[:, 0], d[:, 1])
        self.cumulative = np.concatenate([[0.0], np.cumsum(self.seg_length)])

    @property
    def length(self) -> float:
        """Total length of the closed polyline, m."""
        return float(self.cumulative[-1])

    @property
    def start_pose(self) -> tuple[float, float, float]:
        """(x, y, heading): point 0, facing along the line (central-difference tangent)."""
        x, y = self.points[0]
        t = self.points[1] - self.points[-1]
        return float(x), float(y), math.atan2(t[1], t[0])

    @property
    def start_line(self) -> np.ndarray:
        """The lap-sensor segment (2, 2): across the line at the start, ``start_line_half_length`` each side."""
        x, y, h = self.start_pose
        normal = np.array([-math.sin(h), math.cos(h)]) * self.start_line_half_length
        return np.array([[x, y] + normal, [x, y] - normal])

    def _project(
        self, point: Sequence[float], idx: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        a = self.seg_start if idx is None else self.seg_start[idx]
        b = self.seg_end if idx is None else self.seg_end[idx]
        p = np.asarray(point, dtype=float)
        d = b - a
        len2 = np.maximum(np.einsum("ij,ij->i", d, d), 1e-18)
        t = np.clip(np.einsum("ij,ij->i", p - a, d) / len2, 0.0, 1.0)
        closest = a + t[:, None] * d
        dist = np.hypot(*(p - closest).T)
        return dist, t, closest

    def distance(self, point: Sequence[float]) -> float:
        """Distance from a point to the line's centre, m."""
        dist, _, _ = self._project(point)
        return float(dist.min())

    def arc_position(self, point: Sequence[float], hint: float | None = None, window: float = 0.5) -> float:
        """Arc length (m, in [0, length)) of the closest point of the line.

        With a ``hint``, only the stretch within ``window`` m of arc length of it is searched,
        which keeps the branch at the eight's crossing.
        """
        idx = None
        if hint is not None:
            mid = self.cumulative[:-1] + self.seg_length / 2.0
            gap = np.abs((mid - hint + self.length / 2.0) % self.length - self.length / 2.0)
            idx = np.flatnonzero(gap <= window + self.seg_length)
            if len(idx) == 0:
                idx = None
        dist, t, _ = self._project(point, idx)
        k = int(np.argmin(dist))
        seg = k if idx is None else int(idx[k])
        return float((self.cumulative[seg] + t[k] * self.seg_length[seg]) % self.length)

    def progress(self, s_before: float, s_after: float) -> float:
        """Signed arc distance travelled from ``s_before`` to ``s_after`` (m), wrapped to the shorter way."""
        half = self.length / 2.0
        return float((s_after - s_before + half) % self.length - half)

    def crossed_start_line(self, p_before: Sequence[float], p_after: Sequence[float]) -> bool:
        """Whether moving from ``p_before`` to ``p_after`` crosses the start line going forwards.

        Crossing means going from strictly behind the line to on or past it, within its half
        length of the track: a robot placed on the start pose has not crossed it yet.
        """
        x, y, h = self.start_pose
        tangent = np.array([math.cos(h), math.sin(h)])
        normal = np.array([-tangent[1], tangent[0]])
        p0 = np.asarray(p_before, dtype=float) - (x, y)
        p1 = np.asarray(p_after, dtype=float) - (x, y)
        a0, a1 = float(p0 @ tangent), float(p1 @ tangent)
        if not a0 < 0.0 <= a1:
            return False
        at = p0 + (p1 - p0) * (-a0 / (a1 - a0))
        return abs(float(at @ normal)) <= self.start_line_half_length

    def add_to(self, world: World) -> None:
        """Paint this track on the world's floor."""
        world.add_floor_line(self.points, self.width, closed=True)


def _arc(center: tuple[float, float], radius: float, start: float, stop: float, spacing: float) -> np.ndarray:
    """Points on an arc from angle ``start`` towards ``stop`` (rad), ``stop`` itself left out."""
    n = max(int(math.ceil(abs(stop - start) * radius / spacing)), 1)
    angles = start + (stop - start) * np.arange(n) / n
    return np.column_stack([center[0] + radius * np.cos(angles), center[1] + radius * np.sin(angles)])


def _line(a: Sequence[float], b: Sequence[float], spacing: float) -> np.ndarray:
    """Points from ``a`` towards ``b``, ``b`` itself left out."""
    a_, b_ = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    n = max(int(math.ceil(np.hypot(*(b_ - a_)) / spacing)), 1)
    return a_ + (b_ - a_) * (np.arange(n) / n)[:, None]


def _positive(key: str, value: float) -> float:
    if not (isinstance(value, int | float) and value > 0 and math.isfinite(value)):
        raise ConfigError(key, f"must be a finite number > 0, got {value!r}")
    return float(value)


def circle(radius: float = 1.5, width: float = 0.05, spacing: float = 0.02) -> Track:
    """A circle of ``radius`` m about the origin, started at (radius, 0) going counter-clockwise."""
    r = _positive("radius", radius)
    pts = _arc((0.0, 0.0), r, 0.0, 2 * math.pi, _positive("spacing", spacing))
    return Track("circle", pts, _positive("width", width))


def oval(straight: float = 2.0, radius: float = 1.0, width: float = 0.05, spacing: float = 0.02) -> Track:
    """Two ``straight`` m straights along x joined by semicircles of ``radius`` m; starts mid-bottom heading +x."""
    s, r, h = _positive("straight", straight), _positive("radius", radius), _positive("spacing", spacing)
    half = s / 2.0
    pts = np.vstack(
        [
            _line((0.0, -r), (half, -r), h),
            _arc((half, 0.0), r, -math.pi / 2, math.pi / 2, h),
            _line((half, r), (-half, r), h),
            _arc((-half, 0.0), r, math.pi / 2, 3 * math.pi / 2, h),
            _line((-half, -r), (0.0, -r), h),
        ]
    )
    return Track("oval", pts, _positive("width", width))


def eight(lobe_radius: float = 1.0, lobe_offset: float = 1.5, width: float = 0.05, spacing: float = 0.02) -> Track:
    """A figure eight: lobes of ``lobe_radius`` m centred at (±``lobe_offset``, 0), straights crossing at the origin.

    The straights are the lobes' inner common tangents. The right lobe is run counter-clockwise,
    the left one clockwise; the start is the right lobe's far point (offset + radius, 0).
    """
    r, c, h = (
        _positive("lobe_radius", lobe_radius),
        _positive("lobe_offset", lobe_offset),
        _positive("spacing", spacing),
    )
    if not c > r * 1.05:
        raise ConfigError("lobe_offset", f"must exceed lobe_radius ({r}) by 5% so the straights cross, got {c}")
    alpha = math.acos(r / c)  # angle at a lobe centre between the origin and a tangent point
    tx, ty = c - r * math.cos(alpha), r * math.sin(alpha)
    pts = np.vstack(
        [
            _arc((c, 0.0), r, 0.0, math.pi - alpha, h),
            _line((tx, ty), (-tx, -ty), h),
            _arc((-c, 0.0), r, -alpha, alpha - 2 * math.pi, h),
            _line((-tx, ty), (tx, -ty), h),
            _arc((c, 0.0), r, math.pi + alpha, 2 * math.pi, h),
        ]
    )
    return Track("eight", pts, _positive("width", width))


def eight_length(lobe_radius: float, lobe_offset: float) -> float:
    """Analytic length of ``eight``: four tangent stretches plus two lobe arcs of 2π − 2·acos(r/c)."""
    r, c = lobe_radius, lobe_offset
    return 4.0 * math.sqrt(c * c - r * r) + 2.0 * r * (2.0 * math.pi - 2.0 * math.acos(r / c))


_BUILDERS = {"circle": circle, "oval": oval, "eight": eight}


def make_track(name: str, **params: float) -> Track:
    """Build a track by name (``circle``, ``oval``, ``eight``) with its keyword parameters."""
    builder = _BUILDERS.get(name)
    if builder is None:
        raise ConfigError("track", f"unknown track {name!r}; choose one of {', '.join(TRACK_NAMES)}")
    try:
        return builder(**params)
    except TypeError as err:
        raise ConfigError("track", f"bad parameters for {name!r}: {err}") from None
