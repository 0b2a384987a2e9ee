"""95% confidence intervals for the tables: a mean's (Student t), a paired difference's over two crossed
sets of seeds, and a success rate's (Wilson)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats

LEVEL = 0.95


@dataclass(frozen=True)
class Interval:
    value: float  # the mean, or the rate
    low: float
    high: float
    n: int

    @property
    def half_width(self) -> float:
        return (self.high - self.low) / 2


def mean_ci(values: Sequence[float]) -> Interval:
    """The mean and its two-sided 95% Student-t interval; one value gives an infinitely wide one, none NaN."""
    x = np.asarray([v for v in values if v is not None], dtype=float)
    if x.size == 0:
        return Interval(math.nan, math.nan, math.nan, 0)
    mean = float(x.mean())
    if x.size == 1:
        return Interval(mean, -math.inf, math.inf, 1)
    half = float(stats.t.ppf((1 + LEVEL) / 2, x.size - 1) * x.std(ddof=1) / math.sqrt(x.size))
    return Interval(mean, mean - half, mean + half, int(x.size))


def crossed_mean_ci(differences: Sequence[Sequence[float]]) -> Interval:
    """The mean of a table of paired differences, rows one per training seed and columns one per
    evaluation seed, with a 95% interval that counts both kinds of seed as random.

    Its variance is Var(row means)/rows + Var(column means)/columns, with Satterthwaite's degrees of
    freedom: the two-way ANOVA estimate plus the interaction's share once more, so never narrower
    than it. One row (a single training seed) or one column gives an infinitely wide interval.
    ``n`` is the number of rows.
    """
    d = np.asarray(differences, dtype=float)
    if d.ndim != 2 or d.size == 0 or np.isnan(d).any():
        return Interval(math.nan, math.nan, math.nan, 0)
    rows, columns = d.shape
    mean = float(d.mean())
    if rows == 1 or columns == 1:
        return Interval(mean, -math.inf, math.inf, rows)
    terms = [
        (float(d.mean(axis=1).var(ddof=1)) / rows, rows - 1),
        (float(d.mean(axis=0).var(ddof=1)) / columns, columns - 1),
    ]
    variance = sum(v for v, _ in terms)
    if variance == 0.0:
        return Interval(mean, mean, mean, rows)
    dof = variance**2 / sum(v * v / k for v, k in terms)
    half = float(stats.t.ppf((1 + LEVEL) / 2, dof) * math.sqrt(variance))
    return Interval(mean, mean - half, mean + half, rows)


def rate_ci(successes: int, n: int) -> Interval:
    """A success rate and its 95% Wilson score interval (sound at 0 and n successes, unlike the normal one)."""
    if n <= 0:
        return Interval(math.nan, math.nan, math.nan, 0)
    z = float(stats.norm.ppf((1 + LEVEL) / 2))
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return Interval(p, max(0.0, centre - half), min(1.0, centre + half), n)


def fmt_mean(values: Sequence[float], spec: str = ".2f") -> str:
    """``mean ± half-width`` of the 95% interval, or ``—`` with no values; one value has no ± part."""
    ci = mean_ci(values)
    if ci.n == 0:
        return "—"
    if ci.n == 1:
        return f"{ci.value:{spec}} (n 1)"
    return f"{ci.value:{spec}} ± {ci.half_width:{spec}}"


def fmt_rate(successes: int, n: int) -> str:
    """``k/n (low-high%)``: the count with its 95% Wilson interval."""
    ci = rate_ci(successes, n)
    return f"{successes}/{n} ({ci.low:.0%}-{ci.high:.0%})" if n else "—"
