"""The tmarl ring benchmark: every controller and learned policy at every ring length, with the trivial rows.

    python -m experiments.benchmark env=ring                       # conf/benchmark/ring.yaml
    python -m experiments.benchmark env=ring hydra.run.dir=DIR     # rerun into DIR: finished runs are reused
    python -m experiments.benchmark env=ring hydra.run.dir=DIR study.report_only=true  # DIR's report again

Every row is scored on the evaluation protocol (IDM for ``protocol.override_s``, then the row's
policy for ``protocol.control_s``) at each length in ``study.lengths``, on ``study.eval_seeds``,
under ``study.failsafe``. Seeds are disjoint: learners train on ``study.train_seeds`` or their
row's own ``train_seeds`` (their environments' own streams), ``best.pt`` is chosen on
``study.selection_seeds`` (averaged over ``study.selection_lengths``, by default every length:
``env.eval_lengths`` in training), the
constant's acceleration and the oracle FollowerStopper's desired speed are chosen on the
selection seeds too, and only ``study.eval_seeds`` are reported. A rerun reuses a finished run
only if it was trained with the same settings.

Rows (``study.rows``), each a ``kind``:

- ``controller``: a hand-written controller (``name``, its config's ``overrides``);
- ``constant``: ``controller=constant_accel`` with the best ``accel`` of ``study.constant_accels``
  (by mean return over the lengths, on the selection seeds); on an env with ``env.action=speed_offset``
  (``env_overrides``), ``controller=constant_offset`` with the best ``offset`` of ``study.constant_offsets``:
  the trivial row of a learner that commands speed offsets; on ``env.action=catch_up_gain``,
  ``controller=constant_gain`` with the best ``gain`` of ``study.constant_gains``; a row's own
  ``constants`` replace the study's list (a residual's constants need negative offsets);
- ``follower_stopper_oracle``: FollowerStopper with U tuned per length on the selection seeds
  from ``study.oracle_fractions`` of the analytic equilibrium speed: it knows the length, an oracle;
- ``untrained``: ``controller=untrained``: the learner ``name``'s initial network, one row entry
  per ``init_seeds``;
- ``learner``: ``experiments.train algo=<name>`` per training seed, ``last.pt`` (the primary
  number) and ``best.pt`` beside it.

A learned row's interval is over its training seeds (each the mean over the evaluation seeds);
a controller's over the evaluation seeds. Writes DIR/results.md (a summary over the lengths that
sets each learned row against the best trivial row with as many AVs, by their intervals and paired
on the evaluation seeds, then a table per metric: the
``ring_benchmark_report`` module), DIR/results.json, DIR/lengths.png (saturated velocity, speed std
and fuel against length, the equilibrium drawn in) and DIR/headway.png (the AVs' time headway
against time at ``study.headway_length``). ``study.report_only=true`` writes them again from
DIR/results.json, running nothing, for the rows the command keeps.
"""

from __future__ import annotations

import copy
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
from hydra import compose
from omegaconf import MISSING, DictConfig, OmegaConf

from controllers import equilibrium_speed
from controllers.errors import ConfigError
from experiments import configs, learned, subprocess_train
from experiments.cli import user_overrides
from experiments.schema import ProtocolSchema, typed
from experiments.studies.ring_benchmark_report import (
    METRICS,
    Headways,
    load_results,
    plot_headway,
    plot_lengths,
    save_results,
    summary_lines,
    table_lines,
)
from experiments.tasks.ring import RingTask, env_idm_params
from experiments.tasks.ring_describe import action_text, training_text
from experiments.tasks.ring_protocol import av_time_headways
from marl import LEARNERS


@dataclass
class BenchmarkRowSchema:
    label: str = MISSING
    kind: str = "controller"  # controller, constant, follower_stopper_oracle, untrained or learner
    name: str = ""  # the controller (controller rows) or the algo (untrained and learner rows)
    env: str = "ring"  # ring (one AV) or ring_multi (env.num_avs AVs, 3 by default)
    overrides: list[str] = field(default_factory=list)  # controller rows: controller.*; the others: train
    env_overrides: list[str] = field(default_factory=list)  # controller and constant rows: env.* of their env
    init_seeds: list[int] = field(default_factory=lambda: [0, 1, 2])  # untrained rows: the initialisations
    frames: int = 0  # learner rows: training frames per seed
    train_seeds: list[int] | None = None  # learner rows: their training seeds; None: study.train_seeds
    constants: list[float] | None = None  # constant rows: the values swept; None: the study's list for the action
    note: str = ""  # what differs from the seed, printed in the row after the composed action set (and budget)


@dataclass
class RingBenchmarkSchema:
    module: str = "experiments.studies.ring_benchmark"
    lengths: list[float] = field(default_factory=lambda: [220.0, 230.0, 240.0, 250.0, 260.0, 270.0])
    eval_seeds: list[int] = field(default_factory=lambda: [100, 101, 102, 103, 104])
    selection_seeds: list[int] = field(default_factory=lambda: [1000, 1001])
    # the lengths best.pt is chosen at (training's evaluations average them); None: study.lengths
    selection_lengths: list[float] | None = None
    train_seeds: list[int] = field(default_factory=lambda: [0, 1, 2])
    failsafe: str = "time_headway"
    constant_accels: list[float] = field(default_factory=lambda: [0.0, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0])
    constant_offsets: list[float] = field(default_factory=lambda: [0.0, 0.1, 0.25, 0.5, 0.75, 1.0])
    constant_gains: list[float] = field(default_factory=lambda: [0.25, 0.5, 0.75, 1.0, 1.5])  # m/s, catch_up_gain
    oracle_fractions: list[float] = field(default_factory=lambda: [0.85, 0.9, 0.95, 1.0])
    headway_length: float = 260.0
    parallel: int = 1  # training runs at once (Hydra's joblib launcher)
    # rewrite DIR's report (results.md and the figures) from DIR/results.json, running nothing: a report
    # changed since the run, or the same runs with other rows left out (~study.rows.NAME)
    report_only: bool = False
    protocol: ProtocolSchema = field(default_factory=ProtocolSchema)
    rows: dict[str, BenchmarkRowSchema] = field(default_factory=dict)


KINDS = ("controller", "constant", "follower_stopper_oracle", "untrained", "learner")
TRIVIAL_KINDS = ("constant", "untrained")  # with the random controller: the rows a learned row must beat
TRIVIAL_CONTROLLERS = ("random_accel",)


def env_overrides(row: Any, cfg: Any) -> list[str]:
    return [f"env={row.env}", f"env.failsafe={cfg.failsafe}", *row.env_overrides]


@dataclass(frozen=True)
class ConstantSweep:
    """A constant row's sweep on its env: the study key it comes from, the controller, the values."""

    key: str
    controller: str
    parameter: str
    values: list[float]

    def overrides(self, value: float) -> list[str]:
        return [f"controller.{self.parameter}={value}"]

    def candidates(self) -> list[tuple[str, list[str]]]:
        return [(self.controller, self.overrides(value)) for value in self.values]

    def describe(self, value: float) -> str:
        unit = "m/s^2" if self.parameter == "accel" else "m/s"
        return f"{self.parameter} {value:+g} {unit}"


def constant_sweep(env: Any, cfg: Any, row: Any, key: str) -> ConstantSweep:
    """The sweep of constant row ``row`` (``study.rows.<key>``): its own ``constants``, or the study's list."""
    if env.action == "speed_offset":
        sweep = ConstantSweep("study.constant_offsets", "constant_offset", "offset", list(cfg.constant_offsets))
    elif env.action == "catch_up_gain":
        sweep = ConstantSweep("study.constant_gains", "constant_gain", "gain", list(cfg.constant_gains))
    elif env.action == "continuous":
        sweep = ConstantSweep("study.constant_accels", "constant_accel", "accel", list(cfg.constant_accels))
    else:
        raise ConfigError(
            "env.action",
            f"a constant row needs continuous (accelerations), speed_offset or catch_up_gain (got {env.action})",
        )
    if row.constants is None:
        return sweep
    return replace(sweep, key=f"study.rows.{key}.constants", values=list(row.constants))


def selection_overrides(cfg: Any) -> list[str]:
    """Training's evaluations (its curve and best.pt): the selection seeds at the selection lengths."""
    lengths = cfg.selection_lengths if cfg.selection_lengths is not None else cfg.lengths
    return [
        f"eval_seeds=[{','.join(map(str, cfg.selection_seeds))}]",
        f"env.eval_lengths=[{','.join(f'{float(length):g}' for length in lengths)}]",
    ]


def row_train_seeds(row: Any, cfg: Any) -> list[int]:
    return list(cfg.train_seeds if row.train_seeds is None else row.train_seeds)


def check_train_seeds(seeds: list[int], cfg: Any, key: str) -> None:
    configs.seeds(seeds, key)
    for other in ("eval_seeds", "selection_seeds"):
        if set(seeds) & set(getattr(cfg, other)):
            raise ConfigError(key, f"must be disjoint from study.{other} (got {seeds})")


def train_overrides(row: Any, cfg: Any) -> list[str]:
    return [f"algo={row.name}", *env_overrides(row, cfg), f"frames={row.frames}", *row.overrides]


def controller_node(name: str, overrides: list[str], composer: configs.Compose = configs.plain_compose) -> Any:
    return composer("evaluate", [f"controller={name}", *overrides]).controller


def check(table: DictConfig) -> None:
    cfg = typed(table.study, RingBenchmarkSchema, "study")
    if cfg.report_only:  # the report is of DIR/results.json, under the config its runs were scored with
        return
    composed = configs.memoised_compose()
    for key in ("eval_seeds", "selection_seeds"):
        configs.seeds(getattr(cfg, key), f"study.{key}")
    check_train_seeds(cfg.train_seeds, cfg, "study.train_seeds")
    if set(cfg.eval_seeds) & set(cfg.selection_seeds):
        raise ConfigError("study.selection_seeds", "must be disjoint from study.eval_seeds (they are reported)")
    if not cfg.lengths:
        raise ConfigError("study.lengths", "needs at least one ring length")
    if not cfg.rows:
        raise ConfigError("study.rows", "needs at least one row")
    if cfg.parallel < 1:
        raise ConfigError("study.parallel", f"must be >= 1 (got {cfg.parallel})")
    configs.protocol_config(OmegaConf.structured(cfg.protocol), key="study.protocol")
    for name, row in cfg.rows.items():
        key = f"study.rows.{name}"
        if row.kind not in KINDS:
            raise ConfigError(f"{key}.kind", f"must be one of {', '.join(KINDS)} (got {row.kind!r})")
        with_algo = [f"algo={row.name}", *row.overrides] if row.kind == "untrained" and row.name in LEARNERS else []
        task, env = configs.env_config(composed("train", [*with_algo, *env_overrides(row, cfg)]).env)
        if not isinstance(task, RingTask):
            raise ConfigError(f"{key}.env", f"the benchmark is on the ring (got {row.env})")
        for length in cfg.lengths:
            try:
                task.check(replace(env, length=float(length)))
            except ConfigError as error:
                raise ConfigError("study.lengths", str(error)) from None
        if row.kind == "controller":
            node = controller_node(row.name, list(row.overrides), composed)
            configs.controller_config(node, task, env, key=f"{key}.name")
        if row.kind == "constant":
            sweep = constant_sweep(env, cfg, row, name)
            if not sweep.values:
                raise ConfigError(sweep.key, "needs at least one value")
            base = controller_node(sweep.controller, [], composed)
            for value in sweep.values:  # as its override sets it, without composing each value again
                node = OmegaConf.merge(base, {sweep.parameter: value})
                configs.controller_config(node, task, env, key=sweep.key)
        if row.kind in ("untrained", "learner") and row.name not in LEARNERS:
            raise ConfigError(f"{key}.name", f"must be a learner, one of {', '.join(LEARNERS)} (got {row.name!r})")
        if row.kind == "untrained":
            node = copy.deepcopy(controller_node("untrained", [f"controller.algo={row.name}"], composed))
            node.overrides = list(row.overrides)
            configs.controller_config(node, task, env, key=f"{key}.name")
            configs.algo_config(composed("train", [*with_algo, *env_overrides(row, cfg)]).algo, task, env)
        if row.kind == "learner":
            if row.frames < 1:
                raise ConfigError(f"{key}.frames", f"must be >= 1 (got {row.frames})")
            if row.train_seeds is not None:
                check_train_seeds(row.train_seeds, cfg, f"{key}.train_seeds")
            train_cfg = composed("train", train_overrides(row, cfg))
            task, env = configs.env_config(train_cfg.env)
            configs.algo_config(train_cfg.algo, task, env)


class Benchmark:
    def __init__(self, cfg: RingBenchmarkSchema, folder: Path) -> None:
        self.cfg, self.folder = cfg, folder
        self.started = time.perf_counter()
        self.headways: dict[str, tuple[np.ndarray, np.ndarray]] = {}

    def log(self, text: str) -> None:
        print(f"[{time.perf_counter() - self.started:7.0f} s] {text}", flush=True)

    def env_at(self, row: Any, length: float) -> tuple[Any, Any]:
        """The row's env at ``length``: a learner's (and an untrained network's) as its training composes it."""
        overrides = env_overrides(row, self.cfg)
        if row.kind == "learner":
            overrides = train_overrides(row, self.cfg)
        elif row.kind == "untrained":
            overrides = [f"algo={row.name}", *overrides, *row.overrides]
        task, env = configs.env_config(compose("train", overrides=overrides).env)
        return task, replace(env, length=float(length))

    def episodes(self, task: Any, env: Any, policy: Any, seeds: list[int], headway_label: str = "") -> list[dict]:
        runs = []
        for seed in seeds:
            metrics, trajectory, _ = task.episode(env, policy, seed, self.cfg.protocol)
            runs.append(metrics)
            if headway_label and env.length == self.cfg.headway_length and headway_label not in self.headways:
                self.headways[headway_label] = av_time_headways(trajectory, env.human.length)
        return runs

    def controller(self, task: Any, env: Any, name: str, overrides: list[str], train: list[str] | None = None) -> Any:
        node = controller_node(name, overrides)
        if train:
            node.overrides = list(train)  # the untrained network of a run with these train overrides
        cfg = configs.controller_config(node, task, env)
        return configs.make_controller(task, cfg, env)

    # -- the kinds of row ------------------------------------------------------------------------

    def controller_row(self, key: str, row: Any) -> dict[str, Any]:
        per_length = {}
        for length in self.cfg.lengths:
            task, env = self.env_at(row, length)
            policy = self.controller(task, env, row.name, list(row.overrides))
            per_length[length] = self.episodes(task, env, policy, self.cfg.eval_seeds, row.label)
            self.log(f"{key} at {length:g} m: {summary(per_length[length])}")
        return {"over": "evaluation seeds", "per_length": per_length}

    def selection_returns(
        self, row: Any, candidates: list[tuple[str, list[str]]], lengths: list[float]
    ) -> dict[float, list[float]]:
        """Each candidate's (controller, overrides) mean return on the selection seeds, per length."""
        scores: dict[float, list[float]] = {}
        for length in lengths:
            task, env = self.env_at(row, length)
            scores[length] = [
                float(
                    np.mean(
                        [
                            r["return"]
                            for r in self.episodes(task, env, self.controller(task, env, *c), self.cfg.selection_seeds)
                        ]
                    )
                )
                for c in candidates
            ]
        return scores

    def choose(self, row: Any, candidates: list[tuple[str, list[str]]], lengths: list[float]) -> dict[Any, int]:
        """The best candidate by mean return on the selection seeds: per length, and over all ``lengths``
        (key ``"all"``)."""
        scores = self.selection_returns(row, candidates, lengths)
        best: dict[Any, int] = {length: int(np.argmax(values)) for length, values in scores.items()}
        best["all"] = int(np.argmax(np.mean([scores[length] for length in lengths], axis=0)))
        return best

    def constant_row(self, key: str, row: Any) -> dict[str, Any]:
        _, env = self.env_at(row, self.cfg.lengths[0])
        sweep = constant_sweep(env, self.cfg, row, key)
        lengths = list(self.cfg.lengths)
        scores = self.selection_returns(row, sweep.candidates(), lengths)
        over_lengths = np.mean([scores[length] for length in lengths], axis=0)
        best = int(np.argmax(over_lengths))
        value = sweep.values[best]
        chosen_text = sweep.describe(value)
        seen = ", ".join(f"{v:+g} {score:.0f}" for v, score in zip(sweep.values, over_lengths, strict=True))
        self.log(f"{key}: {sweep.parameter} on the selection seeds, mean return over the lengths: {seen}")
        self.log(f"{key}: the best constant on the selection seeds is {chosen_text} (from {sweep.key})")
        chosen = replace(row, kind="controller", name=sweep.controller, overrides=sweep.overrides(value))
        selection = {f"{v:g}": float(score) for v, score in zip(sweep.values, over_lengths, strict=True)}
        return self.controller_row(key, chosen) | {"chosen": chosen_text, "selection_returns": selection}

    def oracle_row(self, key: str, row: Any) -> dict[str, Any]:
        per_length, chosen = {}, {}
        for length in self.cfg.lengths:
            task, env = self.env_at(row, length)
            v_eq = equilibrium_speed(length / env.num_vehicles - env.human.length, env_idm_params(env))
            speeds = [round(f * v_eq, 3) for f in self.cfg.oracle_fractions]
            candidates = [("follower_stopper", [f"controller.desired_speed={u}"]) for u in speeds]
            best = self.choose(row, candidates, [length])[length]
            policy = self.controller(task, env, *candidates[best])
            per_length[length] = self.episodes(task, env, policy, self.cfg.eval_seeds, row.label)
            chosen[length] = speeds[best]
            self.log(f"{key} at {length:g} m: U = {speeds[best]} m/s; {summary(per_length[length])}")
        return {"over": "evaluation seeds", "per_length": per_length, "chosen": f"U per length {chosen}"}

    def untrained_row(self, key: str, row: Any) -> dict[str, Any]:
        """Every initialisation is its own entry: ``per_init[seed][length]``."""
        per_init: dict[int, dict[float, list[dict]]] = {}
        for init in row.init_seeds:
            per_init[init] = {}
            for length in self.cfg.lengths:
                task, env = self.env_at(row, length)
                overrides = [f"controller.algo={row.name}", f"controller.init_seed={init}"]
                policy = self.controller(task, env, "untrained", overrides, list(row.overrides))
                label = f"{row.label}, init {init}" if init == row.init_seeds[0] else ""
                per_init[init][length] = self.episodes(task, env, policy, self.cfg.eval_seeds, label)
                self.log(f"{key} init {init} at {length:g} m: {summary(per_init[init][length])}")
        return {"over": "evaluation seeds", "per_init": per_init}

    def learner_row(self, key: str, row: Any) -> dict[str, Any]:
        folder = self.folder / "runs" / key
        seeds = row_train_seeds(row, self.cfg)
        overrides = [*train_overrides(row, self.cfg), *selection_overrides(self.cfg)]
        for seed in seeds:
            run = folder / f"seed{seed}"
            if subprocess_train.reusable(run, [*overrides, f"seed={seed}"], f"study.rows.{key}"):
                self.log(f"{key} seed {seed}: reusing {run}")
        started = time.perf_counter()
        trained = subprocess_train.sweep(folder, overrides, seeds, self.cfg.parallel, key)
        if trained:
            self.log(
                f"{key} seeds {trained}: trained {row.frames:,} frames each in {time.perf_counter() - started:.0f} s"
            )
        out: dict[str, Any] = {"over": "training seeds", "checkpoints": {}}
        for which in ("last", "best"):
            per_seed: dict[int, dict[float, list[dict]]] = {}
            for seed in seeds:
                checkpoint = folder / f"seed{seed}" / "checkpoints" / f"{which}.pt"
                per_seed[seed] = {}
                for length in self.cfg.lengths:
                    task, env = self.env_at(row, length)
                    payload = learned.load_checkpoint(str(checkpoint), task.identity(env))
                    policy, _ = learned.policy_from_checkpoint(payload, task.env_source(env))
                    label = f"{row.label} ({which}.pt, seed {seed})" if seed == seeds[0] and which == "last" else ""
                    per_seed[seed][length] = self.episodes(task, env, policy, self.cfg.eval_seeds, label)
                    self.log(f"{key} {which}.pt seed {seed} at {length:g} m: {summary(per_seed[seed][length])}")
            out["checkpoints"][which] = per_seed
        return out

    def row(self, key: str, row: Any) -> dict[str, Any]:
        make = {
            "controller": self.controller_row,
            "constant": self.constant_row,
            "follower_stopper_oracle": self.oracle_row,
            "untrained": self.untrained_row,
            "learner": self.learner_row,
        }[row.kind]
        trivial = row.kind in TRIVIAL_KINDS or (row.kind == "controller" and row.name in TRIVIAL_CONTROLLERS)
        drawn_before = set(self.headways)
        made = make(key, row)
        return {
            "label": row.label,
            "kind": row.kind,
            "env": row.env,
            "trivial": trivial,
            "note": self.note(row),
            "headway_labels": [label for label in self.headways if label not in drawn_before],
            **made,
        }

    def note(self, row: Any) -> str:
        """The row's note, led for a network's rows by its action set (learners: and budget) as composed."""
        if row.kind not in ("untrained", "learner"):
            return row.note
        _, env = self.env_at(row, self.cfg.lengths[0])
        composed = training_text(env, row.frames) if row.kind == "learner" else action_text(env)
        return f"{composed}; {row.note}" if row.note else composed


def summary(runs: list[dict]) -> str:
    return (
        f"return {np.mean([r['return'] for r in runs]):.0f}, "
        f"saturated velocity {np.mean([r['saturated_velocity'] for r in runs]):.3f}, "
        f"speed std {np.mean([r['speed_std'] for r in runs]):.3f}, "
        f"collisions {sum(r['collisions'] for r in runs)}"
    )


def report_text(cfg: RingBenchmarkSchema, results: dict[str, Any], total_s: float | None) -> str:
    lengths = list(cfg.lengths)
    lines = [
        f"The tmarl ring benchmark: 22 vehicles, IDM humans with noise; env.failsafe={cfg.failsafe}; protocol: IDM "
        f"for {cfg.protocol.override_s:g} s, then the row's policy for {cfg.protocol.control_s:g} s (window: the "
        f"last {cfg.protocol.window_s:g} s). Evaluation seeds {cfg.eval_seeds}; the constant's acceleration, the "
        f"oracle's U and best.pt are chosen on the selection seeds {cfg.selection_seeds}, never reported. Each "
        "cell: mean ± the half-width of its 95% Student-t interval.",
        "",
    ]
    lines += summary_lines(results, lengths)
    for metric, title, spec in METRICS:
        lines += table_lines(results, lengths, metric, title, spec)
    lines.append("Total wall time: not recorded." if total_s is None else f"Total wall time: {total_s:.0f} s.")
    return "\n".join(lines) + "\n"


def write_report(
    folder: Path,
    cfg: RingBenchmarkSchema,
    results: dict[str, Any],
    headways: Headways,
    floor: float | None,
    total_s: float | None,
) -> list[str]:
    """DIR/results.md (printed too), DIR/lengths.png and, where there are traces, DIR/headway.png: the
    names written."""
    text = report_text(cfg, results, total_s)
    print(text)
    (folder / "results.md").write_text(text)
    plot_lengths(results, list(cfg.lengths), folder / "lengths.png")
    if not headways:  # a results.json written before it kept the traces
        return ["results.md", "lengths.png"]
    plot_headway(headways, cfg.headway_length, folder / "headway.png", floor)
    return ["results.md", "lengths.png", "headway.png"]


def rewrite_report(folder: Path) -> None:
    """``study.report_only``: the report of DIR/results.json, less the rows this command removes
    (``~study.rows.NAME``), under the study config the runs were scored with."""
    path = folder / "results.json"
    if not path.exists():
        raise ConfigError("study.report_only", f"needs {path} from an earlier run of the benchmark into hydra.run.dir")
    config, results, headways, floor, total_s = load_results(path)
    cfg = typed(OmegaConf.create(config), RingBenchmarkSchema, "study")
    overrides = user_overrides()
    removed = {o.removeprefix("~study.rows.").split("=")[0] for o in overrides if o.startswith("~study.rows.")}
    if any(o.split("=")[0] == "~study.rows" for o in overrides):
        removed = set(results)
    results = {key: result for key, result in results.items() if key not in removed}
    if not results:
        raise ConfigError("study.rows", f"leaves none of the rows of {path}")
    # a results.json written before each row recorded its traces keeps them all
    if all("headway_labels" in result for result in results.values()):
        drawn = {label for result in results.values() for label in result["headway_labels"]}
        headways = {label: h for label, h in headways.items() if label in drawn}
    written = write_report(folder, cfg, results, headways, floor, total_s)
    print(f"rewrote {', '.join(written)} in {folder} from {path} ({len(results)} rows), running nothing")


def run(table: DictConfig, folder: Path) -> None:
    cfg = typed(table.study, RingBenchmarkSchema, "study")
    if cfg.report_only:
        rewrite_report(folder)
        return
    bench = Benchmark(cfg, folder)
    results = {}
    for key, row in cfg.rows.items():
        bench.log(f"row {key}: {row.label}")
        results[key] = bench.row(key, row)
    total = time.perf_counter() - bench.started
    floor = float(table.env.av_min_time_headway) if cfg.failsafe == "time_headway" else None
    save_results(folder / "results.json", OmegaConf.to_container(table.study), results, bench.headways, floor, total)
    written = write_report(folder, cfg, results, bench.headways, floor, total)
    bench.log(f"wrote results.json, {', '.join(written)} in {folder}; total {total:.0f} s")
