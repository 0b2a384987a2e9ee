"""The ring's Table 4.10 of the thesis behind seed 004, regenerated: saturated velocity and speed std.

    python -m experiments.table                  # the full profile (docs/results/ring.md: the latest table)
    python -m experiments.table table=quick      # small budgets, for smoke use (<= 10 minutes)
    python -m experiments.table hydra.run.dir=DIR   # rerun into DIR: finished runs of the same settings are reused

Rows: the analytic equilibrium speed; IDM only, FollowerStopper and PI with saturation on the
1-AV ring (deterministic controllers: over the evaluation seeds); the trivial rows (constant
accelerations, untrained networks); PPO with one AV
on env=ring; distributed PPO, fully independent PPO, VDN and QMIX with 3 AVs on env=ring_multi.
Each learned row trains once per training seed (`python -m experiments.train`, in its own
process, both cores through 2 collector workers), evaluates ``last.pt`` (and ``best.pt`` beside
it) on the evaluation seeds, and reports each metric's mean and 95% interval over the training
seeds. Evaluation seeds are disjoint from the training seeds and from the selection seeds
``best.pt`` is chosen on.

Its parameters are ``study.*`` (conf/study/ring.yaml). Writes DIR/results.md, DIR/results.csv,
DIR/results.json, DIR/saturated_velocity.png (bars),
DIR/rows/<row>/space_time.png (one per row) and DIR/runs/<row>/seed<k>/ (each training run).
"""

from __future__ import annotations

import csv
import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from hydra import compose
from omegaconf import MISSING, DictConfig, OmegaConf

from controllers.errors import ConfigError
from experiments import configs, learned, subprocess_train
from experiments.plots import plt
from experiments.schema import ProtocolSchema, typed
from experiments.stats import mean_ci
from experiments.tasks.ring import RingTask
from experiments.tasks.ring_describe import training_text
from experiments.tasks.ring_protocol import mean_metrics
from marl import LEARNERS


@dataclass
class TableRowSchema:
    label: str = MISSING
    kind: str = "learner"  # equilibrium, controller or learner
    name: str = ""  # the controller (controller rows) or the algo (learner rows)
    env: str = "ring"
    frames: int = 0  # learner rows: training frames per seed
    overrides: list[str] = field(default_factory=list)  # learners: extra train overrides; controllers: controller.*
    seed_value: float | None = None  # the thesis' own Table 4.10 number; None where it has none
    note: str = ""  # what differs from the seed (budget, network, lr, actions), printed in the row


@dataclass
class RingTableSchema:
    module: str = "experiments.studies.ring_table"
    profile: str = "full"
    rows: dict[str, TableRowSchema] = field(default_factory=dict)
    train_seeds: list[int] = field(default_factory=lambda: [0, 1, 2])
    eval_seeds: list[int] = field(default_factory=lambda: [100, 101, 102, 103, 104])
    checkpoint: str = "last"  # last: the policy training ends with; best: best return on the selection seeds (1000+)
    train_overrides: list[str] = field(default_factory=list)  # applied to every training run
    env_overrides: list[str] = field(default_factory=lambda: ["env.failsafe=seed"])  # every row's env
    parallel: int = 1  # training runs at once (Hydra's joblib launcher); each uses collector.workers cores
    protocol: ProtocolSchema = field(default_factory=ProtocolSchema)


KINDS = ("equilibrium", "controller", "learner")
CHECKPOINTS = ("best", "last")


def train_overrides(row: Any, cfg: Any) -> list[str]:
    """The row's `experiments.train` overrides, without seed and output folder."""
    return [
        f"algo={row.name}",
        f"env={row.env}",
        *cfg.env_overrides,
        f"frames={row.frames}",
        *cfg.train_overrides,
        *row.overrides,
    ]


def check(table: DictConfig) -> None:
    cfg = typed(table.study, RingTableSchema, "study")
    configs.seeds(cfg.train_seeds, "study.train_seeds")
    configs.seeds(cfg.eval_seeds, "study.eval_seeds")
    if shared := sorted(set(cfg.eval_seeds) & set(cfg.train_seeds)):
        raise ConfigError("study.eval_seeds", f"must be disjoint from study.train_seeds (both have {shared})")
    if cfg.parallel < 1:
        raise ConfigError("study.parallel", f"must be >= 1 (got {cfg.parallel})")
    if cfg.checkpoint not in CHECKPOINTS:
        raise ConfigError("study.checkpoint", f"must be one of {', '.join(CHECKPOINTS)} (got {cfg.checkpoint!r})")
    if not cfg.rows:
        raise ConfigError("study.rows", "needs at least one row")
    composed = configs.memoised_compose()
    for name, row in cfg.rows.items():
        key = f"study.rows.{name}"
        if row.kind not in KINDS:
            raise ConfigError(f"{key}.kind", f"must be one of {', '.join(KINDS)} (got {row.kind!r})")
        if row.kind == "learner":
            if row.name not in LEARNERS:
                raise ConfigError(f"{key}.name", f"must be a learner, one of {', '.join(LEARNERS)} (got {row.name!r})")
            if row.frames < 1:
                raise ConfigError(f"{key}.frames", f"must be >= 1 (got {row.frames})")
            train_cfg = composed("train", train_overrides(row, cfg))
            task, env = configs.env_config(train_cfg.env)
            configs.algo_config(train_cfg.algo, task, env)
            configs.collector_config(train_cfg.collector)
        else:
            task, env = configs.env_config(composed("train", [f"env={row.env}", *cfg.env_overrides]).env)
            if not isinstance(task, RingTask):
                raise ConfigError(f"{key}.env", f"the table is on the ring protocol (got {row.env})")
            if row.kind == "controller":
                node = composed("evaluate", [f"controller={row.name}", *row.overrides]).controller
                configs.controller_config(node, task, env, key=f"{key}.name")
    configs.protocol_config(OmegaConf.structured(cfg.protocol), key="study.protocol")


class Table:
    """Runs each row and collects its per-seed metrics."""

    def __init__(self, cfg: Any, folder: Path) -> None:
        self.cfg, self.folder = cfg, folder
        self.protocol = cfg.protocol
        self.eval_seeds = list(cfg.eval_seeds)
        self.started = time.perf_counter()

    def log(self, text: str) -> None:
        print(f"[{time.perf_counter() - self.started:7.0f} s] {text}", flush=True)

    def evaluate(self, task: Any, env_cfg: Any, policy: Any, name: str, plot: bool) -> list[dict[str, Any]]:
        runs = []
        for k, seed in enumerate(self.eval_seeds):
            metrics, trajectory, _ = task.episode(env_cfg, policy, seed, self.protocol)
            runs.append(metrics)
            if plot and k == 0:
                folder = self.folder / "rows" / name
                folder.mkdir(parents=True, exist_ok=True)
                task.plots(trajectory, folder, f"{self.cfg.rows[name].label} on {task.name}, eval seed {seed}")
        return runs

    def controller(self, name: str, row: Any) -> list[dict[str, Any]]:
        task, env_cfg = configs.env_config(compose("train", overrides=[f"env={row.env}", *self.cfg.env_overrides]).env)
        node = compose("evaluate", overrides=[f"controller={row.name}", *row.overrides]).controller
        policy = configs.make_controller(task, configs.controller_config(node, task, env_cfg), env_cfg)
        runs = self.evaluate(task, env_cfg, policy, name, plot=True)
        return [dict(r, seed=s) for r, s in zip(runs, self.eval_seeds)]

    def train(self, name: str, row: Any) -> Path:
        """Every training seed, each in its own process (one Hydra sweep), ``parallel`` at a time; reused when
        finished. Returns the row's runs folder (``seed<k>/`` in it)."""
        folder = self.folder / "runs" / name
        overrides = [
            *train_overrides(row, self.cfg),
            f"final_eval_seeds=[{','.join(str(s) for s in self.eval_seeds)}]",  # metrics.json: the last policy
        ]
        for seed in self.cfg.train_seeds:
            run = folder / f"seed{seed}"
            if subprocess_train.reusable(run, [*overrides, f"seed={seed}"], f"study.rows.{name}", self.cfg.checkpoint):
                self.log(f"{name} seed {seed}: reusing {run}")
        started = time.perf_counter()
        trained = subprocess_train.sweep(folder, overrides, list(self.cfg.train_seeds), self.cfg.parallel, name)
        if trained:
            self.log(
                f"{name} seeds {trained}: trained {row.frames} frames each in {time.perf_counter() - started:.0f} s"
            )
        return folder

    def learner_env(self, row: Any) -> tuple[Any, Any]:
        """The task and env config a learner row trains and is scored on, as composed from its overrides."""
        return configs.env_config(compose("train", overrides=train_overrides(row, self.cfg)).env)

    def learner(self, name: str, row: Any, task: Any, env_cfg: Any) -> list[dict[str, Any]]:
        runs = []
        folder = self.train(name, row)
        other = next(c for c in CHECKPOINTS if c != self.cfg.checkpoint)
        for k, seed in enumerate(self.cfg.train_seeds):
            scored = {}
            for which in (self.cfg.checkpoint, other):
                checkpoint = folder / f"seed{seed}" / "checkpoints" / f"{which}.pt"
                payload = learned.load_checkpoint(str(checkpoint), task.identity(env_cfg))
                policy, _ = learned.policy_from_checkpoint(payload, task.env_source(env_cfg))
                plot = k == 0 and which == self.cfg.checkpoint
                scored[which] = mean_metrics(self.evaluate(task, env_cfg, policy, name, plot=plot))
            metrics = scored[self.cfg.checkpoint]
            runs.append(dict(metrics, seed=seed, other_saturated_velocity=scored[other]["saturated_velocity"]))
            self.log(
                f"{name} seed {seed}: {self.cfg.checkpoint}.pt saturated velocity {metrics['saturated_velocity']:.3f}, "
                f"speed std {metrics['speed_std']:.3f}, return {metrics['return']:.0f}, collisions "
                f"{metrics['collisions']}; {other}.pt {scored[other]['saturated_velocity']:.3f}"
            )
        return runs

    @staticmethod
    def learner_note(row: Any, env_cfg: Any) -> str:
        """A learner's budget and action set as composed, then the row's note."""
        composed = training_text(env_cfg, row.frames)
        return f"{composed}; {row.note}" if row.note else composed

    def row(self, name: str, row: Any) -> dict[str, Any]:
        note = row.note
        if row.kind == "learner":
            task, env_cfg = self.learner_env(row)
            runs, over = self.learner(name, row, task, env_cfg), "training seeds"
            note = self.learner_note(row, env_cfg)
        else:
            runs, over = self.controller(name, row), "evaluation seeds"
            if row.kind == "equilibrium":
                runs = [{"saturated_velocity": r["equilibrium_speed"], "speed_std": 0.0, "collisions": 0} for r in runs]
        label = f"{row.label} ({note})" if note else row.label
        return {"row": name, "label": label, "env": row.env, **summarise(runs)} | {
            "collisions": int(sum(r.get("collisions", 0) for r in runs)),
            "seeds": len(runs),
            "over": over,
            "seed_value": row.seed_value,
            "runs": runs,
        }


# (metric, column title, format): each cell is the mean and its 95% interval over the row's seeds
COLUMNS = (
    ("return", "control-phase return", ".0f"),
    ("saturated_velocity", "saturated velocity", ".3f"),
    ("speed_std", "speed std", ".3f"),
    ("fuel_l_per_100km", "fuel L/100 km", ".2f"),
    ("av_min_time_headway_control", "AV min time headway s", ".2f"),
)
OTHER_VELOCITY = ("other_saturated_velocity", "saturated velocity", ".3f")


def summarise(runs: list[dict[str, Any]]) -> dict[str, float | None]:
    """Each column's mean over the runs and the half-width of its 95% Student-t interval (None: no interval)."""
    out: dict[str, float | None] = {}
    for key, _, _ in COLUMNS + (OTHER_VELOCITY,):
        ci = mean_ci([r[key] for r in runs if r.get(key) is not None])
        out[f"{key}_mean"] = None if ci.n == 0 else ci.value
        out[f"{key}_ci95"] = None if ci.n < 2 else ci.half_width
    return out


def cell(row: dict[str, Any], key: str, spec: str) -> str:
    mean, half = row[f"{key}_mean"], row[f"{key}_ci95"]
    if mean is None:
        return "—"
    return f"{mean:{spec}}" if half is None else f"{mean:{spec}} ± {half:{spec}}"


def markdown(rows: list[dict[str, Any]], cfg: Any) -> str:
    other = next(c for c in CHECKPOINTS if c != cfg.checkpoint)
    titles = [title for _, title, _ in COLUMNS]
    lines = [
        f"The ring protocol ({cfg.protocol.override_s:g} s IDM, then {cfg.protocol.control_s:g} s of control, the "
        f"last {cfg.protocol.window_s:g} s measured; return and time headway over the controlled phase); profile "
        f"`{cfg.profile}`; learned rows score `{cfg.checkpoint}.pt` (the last column: `{other}.pt`); evaluation "
        f"seeds {list(cfg.eval_seeds)}, training seeds {list(cfg.train_seeds)}; every row's env: "
        f"{' '.join(cfg.env_overrides) or 'the defaults'}. Each cell: the mean ± the half-width of its 95% "
        "Student-t interval, over the seeds the row names.",
        "",
        f"| row | env | {' | '.join(titles)} | seed's Table 4.10 | collisions | seeds | {other}.pt velocity |",
        "|---|---|" + "---|" * len(titles) + "---|---|---|---|",
    ]
    for r in rows:
        seed_value = "—" if r["seed_value"] is None else f"{r['seed_value']:.2f}"
        cells = " | ".join(cell(r, key, spec) for key, _, spec in COLUMNS)
        lines.append(
            f"| {r['label']} | {r['env']} | {cells} | {seed_value} | {r['collisions']} | {r['seeds']} {r['over']} | "
            f"{cell(r, *OTHER_VELOCITY[::2])} |"
        )
    return "\n".join(lines) + "\n"


def write_csv(rows: list[dict[str, Any]], path: Path) -> None:
    columns = ["row", "label", "env"]
    columns += [f"{key}_{part}" for key, _, _ in COLUMNS + (OTHER_VELOCITY,) for part in ("mean", "ci95")]
    columns += ["seed_value", "collisions", "seeds", "over"]
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=columns, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)


def run(table_cfg: DictConfig, folder: Path) -> None:
    cfg = typed(table_cfg.study, RingTableSchema, "study")
    table = Table(cfg, folder)
    learned = [name for name, row in cfg.rows.items() if row.kind == "learner"]
    table.log(
        f"profile {cfg.profile}: {len(cfg.rows)} rows, {len(learned)} learned x {len(cfg.train_seeds)} training "
        f"seeds, {len(cfg.eval_seeds)} evaluation episodes each; writing {folder}"
    )
    rows = []
    for name, row in cfg.rows.items():
        result = table.row(name, row)
        rows.append(result)
        table.log(
            f"row {row.label}: saturated velocity {cell(result, 'saturated_velocity', '.3f')} m/s, "
            f"speed std {cell(result, 'speed_std', '.3f')}, return {cell(result, 'return', '.0f')}"
        )
    text = markdown(rows, cfg)
    print(text)
    (folder / "results.md").write_text(text)
    write_csv(rows, folder / "results.csv")
    (folder / "results.json").write_text(json.dumps(rows, indent=2) + "\n")
    table_bars(rows, folder / "saturated_velocity.png", f"ring, saturated velocity ({cfg.profile} profile)")
    (folder / "table_config.yaml").write_text(OmegaConf.to_yaml(OmegaConf.structured(cfg)))
    table.log(f"wrote {folder}/results.md, results.csv, saturated_velocity.png, rows/*/space_time.png")


def table_bars(rows: list[dict[str, Any]], path: Path, title: str = "") -> None:
    """Saturated velocity per row with its 95% interval, and the seed's own number as a marker where it has one."""
    labels = [r["label"] for r in rows]
    x = np.arange(len(rows))
    fig, ax = plt.subplots(figsize=(max(6, 1.1 * len(rows)), 4.5), dpi=120)
    errors = [r["saturated_velocity_ci95"] or 0.0 for r in rows]
    ax.bar(x, [r["saturated_velocity_mean"] for r in rows], yerr=errors, capsize=4, color="tab:blue")
    seeded = [(k, r["seed_value"]) for k, r in enumerate(rows) if r["seed_value"] is not None]
    if seeded:
        ax.scatter(*zip(*seeded), marker="D", color="tab:red", zorder=3, label="seed's Table 4.10")
        ax.legend(loc="lower right")
    ax.set_xticks(x, labels, rotation=30, ha="right", fontsize=8)
    ax.set_ylabel("saturated velocity (m/s)")
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
