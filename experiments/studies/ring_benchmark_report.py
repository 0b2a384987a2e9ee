"""The ring benchmark's report: the summary over the lengths, a table per metric, and the figures.

Each row's result (``Benchmark.row``) holds its runs as ``per_length`` (controllers),
``per_init`` (untrained networks, one entry per initialisation) or ``checkpoints`` (learners: ``last``
and ``best``, per training seed). A *unit* is what an interval is taken over: an evaluation seed's run
for a controller, a training seed's runs over the evaluation seeds for a learner.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from experiments.plots import plt
from experiments.stats import crossed_mean_ci, fmt_mean, mean_ci

METRICS = (  # (key, what the table calls it, format)
    ("return", "control-phase return (the training objective)", ".0f"),
    ("saturated_velocity", "saturated velocity, m/s (last window)", ".3f"),
    ("speed_std", "speed std, m/s (last window)", ".3f"),
    ("fuel_l_per_100km", "fuel, L/100 km, all vehicles (last window)", ".2f"),
    ("av_fuel_l_per_100km", "fuel, L/100 km, the AVs (last window)", ".2f"),
    # a crawling ring covers almost no distance, and its L/100 km runs away; the rate does not
    ("fuel_l_per_h", "fuel rate, L/h per vehicle (last window)", ".3f"),
    ("av_min_time_headway_control", "the AVs' minimum time headway, s (controlled phase)", ".2f"),
    ("av_min_gap_control", "the AVs' minimum gap, m (controlled phase)", ".2f"),
    ("min_time_to_collision", "minimum time-to-collision, s (last window)", ".2f"),
    ("throughput", "throughput, vehicles/h past a point (last window)", ".0f"),
    ("stopped_fraction_control", "vehicle-time stopped (< 0.5 m/s), controlled phase", ".3f"),
    ("collisions", "collisions (controlled phase)", ".0f"),
)


def entries(result: dict[str, Any]) -> list[tuple[str, dict[float, list[Any]]]]:
    """A row's table lines: (label suffix, {length: its units}), a unit being an evaluation seed's run
    (controllers) or a training seed's runs over the evaluation seeds (learners)."""
    if "per_length" in result:
        return [("", result["per_length"])]
    if "per_init" in result:
        return [(f", init {init}", runs) for init, runs in result["per_init"].items()]
    lines = []
    for which, per_seed in result["checkpoints"].items():
        seeds = list(per_seed)
        lengths = list(per_seed[seeds[0]])
        lines.append((f", {which}.pt", {length: [per_seed[s][length] for s in seeds] for length in lengths}))
    return lines


def unit_values(runs: Any, metric: str) -> list[float | None]:
    """Per unit: a run's metric, or (learners: a list of runs per training seed) its mean over the runs."""
    out: list[float | None] = []
    for unit in runs:
        if isinstance(unit, list):
            values = [r.get(metric) for r in unit if r.get(metric) is not None]
            out.append(float(np.mean(values)) if values else None)
        else:
            out.append(unit.get(metric))
    return out


def table_lines(results: dict[str, Any], lengths: list[float], metric: str, title: str, spec: str) -> list[str]:
    lines = [
        f"### {title}",
        "",
        "| row | seeds | " + " | ".join(f"{length:g} m" for length in lengths) + " | mean over lengths |",
        "|---|---|" + "---|" * (len(lengths) + 1),
    ]
    for result in results.values():
        for suffix, per_length in entries(result):
            cells, means = [], []
            for length in lengths:
                values = unit_values(per_length[length], metric)
                cells.append(
                    fmt_mean([v for v in values if v is not None], spec)
                    if metric != "collisions"
                    else f"{sum(v or 0 for v in values):.0f}"
                )
                known = [v for v in values if v is not None]
                means.append(float(np.mean(known)) if known else None)
            n = len(per_length[lengths[0]])
            known_means = [m for m in means if m is not None]
            overall = f"{np.mean(known_means):{spec}}" if known_means else "—"
            note = f" ({result['note']})" if result["note"] else ""
            chosen = f" [{result['chosen']}]" if "chosen" in result else ""
            over = result["over"] if n != 1 else result["over"].removesuffix("s")  # "1 training seed"
            lines.append(
                f"| {result['label']}{suffix}{note}{chosen} | {n} {over} | " + " | ".join(cells) + f" | {overall} |"
            )
    return [*lines, ""]


def equilibrium_points(results: dict[str, Any], lengths: list[float]) -> list[float]:
    """The analytic uniform-flow speed at each length, as the runs computed it from their own env."""
    _, per_length = entries(next(iter(results.values())))[0]
    return [
        float(np.mean([v for v in unit_values(per_length[L], "equilibrium_speed") if v is not None])) for L in lengths
    ]


def several_avs(per_length: dict[float, list[Any]]) -> bool:
    """Whether a row's runs had more than one AV (drawn dashed)."""
    unit = next(iter(per_length.values()))[0]
    run = unit[0] if isinstance(unit, list) else unit
    return run.get("num_avs", 1) > 1


FUEL_TOP = 60.0  # L/100 km: a standing ring burns fuel and covers no distance, far above; off the chart


def plot_lengths(results: dict[str, Any], lengths: list[float], path: Path) -> None:
    """Saturated velocity, speed std and fuel against length: a row of panels for the one-AV rows and one
    for the rows with several AVs, each with its legend beside it (``last.pt`` only for learners)."""
    panels = (
        ("saturated_velocity", "saturated velocity, m/s"),
        ("speed_std", "speed std, m/s"),
        ("fuel_l_per_100km", "fuel, L/100 km (all vehicles)"),
    )
    groups: dict[bool, list[tuple[str, dict[float, list[Any]]]]] = {False: [], True: []}
    for result in results.values():
        for suffix, per_length in entries(result):
            if not suffix.endswith("best.pt"):
                groups[several_avs(per_length)].append((f"{result['label']}{suffix}", per_length))
    shown = [(many, lines) for many, lines in groups.items() if lines]
    fig, axes = plt.subplots(len(shown), 3, figsize=(20, 5.5 * len(shown)), dpi=100, squeeze=False)
    colors = plt.get_cmap("tab20").colors + plt.get_cmap("tab20b").colors  # a 3-AV group has over 20 lines
    for row_axes, (many, lines) in zip(axes, shown, strict=True):
        for ax, (metric, ylabel) in zip(row_axes, panels, strict=True):
            for k, (label, per_length) in enumerate(lines):
                cis = [mean_ci([v for v in unit_values(per_length[L], metric) if v is not None]) for L in lengths]
                means = np.array([c.value for c in cis])
                half = np.array([c.half_width if np.isfinite(c.half_width) else 0.0 for c in cis])
                color = colors[k % len(colors)]
                ax.plot(lengths, means, "-", color=color, marker="o", markersize=3, label=label)
                if metric != "fuel_l_per_100km" or np.nanmax(means) < FUEL_TOP:  # no shading for a row off the chart
                    ax.fill_between(lengths, means - half, means + half, color=color, alpha=0.12)
            if metric == "saturated_velocity":
                v_eq = equilibrium_points(results, lengths)
                ax.plot(lengths, v_eq, color="black", linestyle="--", label="uniform-flow equilibrium (analytic)")
            ax.set(xlabel="ring length, m", ylabel=ylabel, title=f"{'several AVs' if many else 'one AV'}: {ylabel}")
            ax.grid(alpha=0.3)
        row_axes[2].set_yscale("log")
        row_axes[2].set_ylim(8, FUEL_TOP)
        handles, labels = row_axes[0].get_legend_handles_labels()
        row_axes[2].legend(handles, labels, fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    fig.suptitle("ring benchmark: mean and 95% CI over the evaluation seeds (learners: over training seeds)")
    fig.tight_layout()
    fig.savefig(path, bbox_inches="tight")
    plt.close(fig)


def plot_headway(
    headways: dict[str, tuple[np.ndarray, np.ndarray]], length: float, path: Path, floor: float | None = None
) -> None:
    """Each row's AV time headway against time; ``floor``: the fail-safe's minimum, drawn as a line."""
    fig, ax = plt.subplots(figsize=(10, 4.5), dpi=110)
    colors = plt.get_cmap("tab20").colors  # more rows than tab10 has colours
    for k, (label, (times, values)) in enumerate(headways.items()):
        ax.plot(times, values, linewidth=0.8, label=label, color=colors[k % len(colors)])
    if floor is not None:
        ax.axhline(floor, color="black", linestyle="--", linewidth=1.0, label=f"fail-safe minimum {floor:g} s")
    ax.set(
        xlabel="time, s",
        ylabel="AV time headway (gap / speed), s",
        ylim=(0, 6),
        title=f"the AVs' time headway at {length:g} m, first evaluation seed (controlled phase)",
    )
    ax.grid(alpha=0.3)
    ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


SUMMARY_COLUMNS = (  # (key, column, format): means over the lengths
    ("saturated_velocity", "saturated velocity, m/s", ".3f"),
    ("speed_std", "speed std, m/s", ".3f"),
    ("fuel_l_per_100km", "fuel, L/100 km", ".2f"),
    ("av_fuel_l_per_100km", "AVs' fuel, L/100 km", ".2f"),
    ("fuel_l_per_h", "fuel, L/h per vehicle", ".3f"),
)
LOWEST_COLUMNS = (  # (key, column): the lowest over every length and run
    ("av_min_time_headway_control", "AVs' lowest time headway, s"),
    ("min_time_to_collision", "lowest time-to-collision, s"),
)


def unit_means(per_length: dict[float, list[Any]], lengths: list[float], metric: str) -> list[float]:
    """Each unit's metric averaged over the lengths (units are in the same order at every length)."""
    columns = [unit_values(per_length[length], metric) for length in lengths]
    means = []
    for values in zip(*columns, strict=True):
        known = [v for v in values if v is not None]
        if known:
            means.append(float(np.mean(known)))
    return means


def runs_of(per_length: dict[float, list[Any]]) -> list[dict]:
    """Every run of an entry, at every length."""
    return [r for units in per_length.values() for unit in units for r in (unit if isinstance(unit, list) else [unit])]


def lowest(per_length: dict[float, list[Any]], metric: str) -> float | None:
    values = [r[metric] for r in runs_of(per_length) if r.get(metric) is not None]
    return min(values) if values else None


def per_eval_seed(per_length: dict[float, list[Any]], lengths: list[float], metric: str) -> np.ndarray:
    """(units, evaluation seeds): each run's metric averaged over the lengths; a controller's runs are one
    unit. Every row runs the same evaluation seeds in the same order, so the columns pair across rows."""
    at_lengths = []
    for length in lengths:
        units = per_length[length]
        runs = units if isinstance(units[0], list) else [units]
        at_lengths.append([[np.nan if r.get(metric) is None else r[metric] for r in unit] for unit in runs])
    return np.nanmean(np.asarray(at_lengths, dtype=float), axis=0)


Trivial = tuple[str, list[float], np.ndarray]  # label, its returns per unit, its returns per evaluation seed


def best_trivial(trivial: list[Trivial]) -> Trivial | None:
    return max(trivial, key=lambda t: float(np.mean(t[1]))) if trivial else None


def against_trivial(returns: list[float], best: Trivial | None) -> str:
    """A learned line's returns (one per unit) against the best trivial line (by mean) with as many AVs."""
    if best is None:
        return "no trivial row with as many AVs"
    best_label, theirs_returns, _ = best
    ours, theirs = mean_ci(returns), mean_ci(theirs_returns)
    change = 100.0 * (ours.value / theirs.value - 1.0)
    if ours.value <= theirs.value:
        verdict = "below"
    elif ours.low > theirs.high:
        verdict = "above, the intervals apart"
    else:
        verdict = "above, the intervals overlap"
    return f"{change:+.1f} % against {best_label} ({theirs.value:.0f}): {verdict}"


def paired_against_trivial(per_seed: np.ndarray, best: Trivial | None) -> str:
    """The learned line minus the best trivial line, evaluation seed by evaluation seed (common random
    numbers): the mean difference and its 95% interval over the training and the evaluation seeds."""
    if best is None:
        return ""
    theirs = best[2]
    if theirs.shape[1] != per_seed.shape[1]:
        return "— (other evaluation seeds)"
    diff = crossed_mean_ci(per_seed - theirs)
    if diff.n == 0:
        return "—"
    if diff.low > 0:
        verdict = "above 0"
    elif diff.high < 0:
        verdict = "below 0"
    else:
        verdict = "holds 0"
    return f"{diff.value:+.0f} ± {diff.half_width:.0f}, the interval {verdict}"


def summary_lines(results: dict[str, Any], lengths: list[float]) -> list[str]:
    """One line per row entry: means over the lengths with the return's 95% interval, the lowest headway
    and time-to-collision, the collisions, and (learned rows) the return against the best trivial row, by
    their intervals and paired on the evaluation seeds."""
    header = ["row", "seeds", "return", *(c[1] for c in SUMMARY_COLUMNS), *(c[1] for c in LOWEST_COLUMNS)]
    lines = [
        "### means over the lengths",
        "",
        "Every column is the mean over the lengths, but the lowest headway and time-to-collision (over every"
        " length and run) and the collisions (their sum). The return's interval is over the units, each"
        " averaged over the lengths first. The last two columns set each learned row against the best trivial"
        " row (a constant, an untrained network, random) with as many AVs, first by their intervals, then"
        " paired: the return minus that row's on the same evaluation seed, averaged, with an interval over"
        " the training and the evaluation seeds (`experiments.stats.crossed_mean_ci`).",
        "",
        "| "
        + " | ".join([*header, "collisions", "return against the best trivial row", "paired difference from it"])
        + " |",
        "|---" * (len(header) + 3) + "|",
    ]
    trivial: dict[bool, list[Trivial]] = {False: [], True: []}
    entries_out = []
    for result in results.values():
        for suffix, per_length in entries(result):
            returns = unit_means(per_length, lengths, "return")
            chosen = f" [{result['chosen']}]" if result.get("kind") == "constant" and "chosen" in result else ""
            label = f"{result['label']}{suffix}{chosen}"
            many = several_avs(per_length)
            if result.get("trivial"):
                trivial[many].append((label, returns, per_eval_seed(per_length, lengths, "return")))
            entries_out.append((result, label, per_length, returns, many))
    for result, label, per_length, returns, many in entries_out:
        n = len(per_length[lengths[0]])
        over = result["over"] if n != 1 else result["over"].removesuffix("s")
        cells = [label, f"{n} {over}", fmt_mean(returns, ".0f")]
        for metric, _, spec in SUMMARY_COLUMNS:
            means = unit_means(per_length, lengths, metric)
            cells.append(f"{np.mean(means):{spec}}" if means else "—")
        for metric, _ in LOWEST_COLUMNS:
            value = lowest(per_length, metric)
            cells.append("—" if value is None else f"{value:.2f}")
        collisions = sum(r.get("collisions", 0) for r in runs_of(per_length))
        cells.append(f"{collisions:.0f}")
        if result.get("kind") == "learner":
            best = best_trivial(trivial[many])
            cells.append(against_trivial(returns, best))
            cells.append(paired_against_trivial(per_eval_seed(per_length, lengths, "return"), best))
        else:
            cells.extend(["", ""])
        lines.append("| " + " | ".join(cells) + " |")
    return [*lines, ""]


Headways = dict[str, tuple[np.ndarray, np.ndarray]]  # a row's label: (times, its AVs' time headway)


def save_results(
    path: Path, config: dict[str, Any], rows: dict[str, Any], headways: Headways, floor: float | None, total_s: float
) -> None:
    """DIR/results.json: the study's config, every row's runs, and what the figures and the last line need,
    so that ``load_results`` gives the report back without running anything."""
    payload = {
        "config": config,
        "rows": rows,
        "headways": {label: [times.tolist(), values.tolist()] for label, (times, values) in headways.items()},
        "av_min_time_headway": floor,
        "total_s": total_s,
    }
    path.write_text(json.dumps(payload, indent=1, default=str) + "\n")


def _by_length(per_length: dict[str, Any]) -> dict[float, Any]:
    return {float(length): units for length, units in per_length.items()}


def load_results(path: Path) -> tuple[dict[str, Any], dict[str, Any], Headways, float | None, float | None]:
    """``save_results``'s file back: (config, rows, headways, fail-safe floor, total seconds), with the
    lengths, initialisations and training seeds that JSON keeps as strings as numbers again."""
    payload = json.loads(path.read_text())
    rows = payload["rows"]
    for result in rows.values():
        if "per_length" in result:
            result["per_length"] = _by_length(result["per_length"])
        if "per_init" in result:
            result["per_init"] = {int(init): _by_length(runs) for init, runs in result["per_init"].items()}
        if "checkpoints" in result:
            result["checkpoints"] = {
                which: {int(seed): _by_length(runs) for seed, runs in per_seed.items()}
                for which, per_seed in result["checkpoints"].items()
            }
    headways = {
        label: (np.asarray(times, dtype=float), np.asarray(values, dtype=float))
        for label, (times, values) in payload.get("headways", {}).items()
    }
    return payload["config"], rows, headways, payload.get("av_min_time_headway"), payload.get("total_s")
