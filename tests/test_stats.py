"""The confidence intervals behind every table: coverage checked by simulation, edge cases by hand."""

import math

import numpy as np
import pytest

from experiments.stats import crossed_mean_ci, mean_ci


def crossed_table(rng: np.random.Generator, rows: int, columns: int, sd_row: float, sd_column: float) -> np.ndarray:
    row = rng.normal(0.0, sd_row, (rows, 1))
    column = rng.normal(0.0, sd_column, (1, columns))
    return 10.0 + row + column + rng.normal(0.0, 1.0, (rows, columns))


def test_the_crossed_interval_covers_the_true_mean_about_95_percent_of_the_time():
    rng = np.random.default_rng(0)
    for sd_row, sd_column in ((3.0, 0.0), (0.0, 3.0), (2.0, 2.0), (0.0, 0.0)):
        hits = 0
        for _ in range(2000):
            ci = crossed_mean_ci(crossed_table(rng, 5, 5, sd_row, sd_column))
            hits += ci.low <= 10.0 <= ci.high
        assert 0.93 <= hits / 2000 <= 0.995, (sd_row, sd_column, hits)


def test_the_crossed_interval_counts_the_evaluation_seeds_spread_that_a_mean_over_training_seeds_misses():
    rng = np.random.default_rng(1)
    table = crossed_table(rng, 5, 5, sd_row=0.1, sd_column=5.0)
    over_rows = mean_ci(table.mean(axis=1))  # the training seeds alone: blind to the shared evaluation seeds
    crossed = crossed_mean_ci(table)
    assert crossed.value == pytest.approx(over_rows.value)
    assert crossed.half_width > 3 * over_rows.half_width


def test_a_constant_difference_is_exact_and_one_training_seed_is_unbounded():
    exact = crossed_mean_ci(np.full((3, 5), 7.0))
    assert (exact.value, exact.low, exact.high, exact.n) == (7.0, 7.0, 7.0, 3)
    single = crossed_mean_ci([[1.0, 2.0, 3.0]])
    assert single.value == 2.0 and single.low == -math.inf and single.high == math.inf
    assert crossed_mean_ci([[1.0, math.nan], [2.0, 3.0]]).n == 0  # a missing run is not silently dropped
