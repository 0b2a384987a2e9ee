"""Every numeric key of every schema, given a bad value, is refused in one line before anything runs.

Floats get NaN and infinity, ints -1; each goes through the entry point's own pre-check
(``experiments.cli.precheck``, what the command line runs before Hydra starts the job). The keys
are read from the composed configs, so a new task's, controller's or algorithm's keys are fuzzed
without an edit here.
"""

from __future__ import annotations

import contextlib
import importlib
import io
from collections.abc import Iterator

import pytest
from hydra import compose, initialize_config_module
from omegaconf import DictConfig, ListConfig

from experiments import cli, configs, schema, tasks
from experiments.table import STUDIES
from marl import LEARNERS


def leaves(node: DictConfig, prefix: str = "") -> Iterator[tuple[str, str, list]]:
    """(key, kind, value) of every int, float and list of numbers."""
    for name, value in node.items():
        key = f"{prefix}{name}"
        if isinstance(value, DictConfig):
            yield from leaves(value, key + ".")
        elif isinstance(value, ListConfig):
            if len(value) and all(isinstance(x, int | float) and not isinstance(x, bool) for x in value):
                yield key, "list", list(value)
        elif isinstance(value, float):
            yield key, "float", [value]
        elif isinstance(value, int) and not isinstance(value, bool):
            yield key, "int", [value]


def bad_values(kind: str, value: list) -> list[str]:
    if kind == "float":
        return ["nan", "inf"]
    if kind == "int":
        return ["-1"]
    return ["[" + ",".join(["nan", *map(str, value[1:])]) + "]"]


def combinations() -> list[tuple[str, list[str], tuple[str, ...]]]:
    """(entry point, base overrides, the key prefixes fuzzed there): every task, controller, algo, study."""
    found, seen = [], set()

    def trains(algo: str, task: tasks.Task) -> bool:
        needs = LEARNERS[algo].needs
        return needs <= task.offers(task.schema()) and task.requires <= needs

    for name, task in tasks.load().items():
        fits = [a for a in LEARNERS if trains(a, task)]
        if fits:
            found.append(("train", [f"env={name}", f"algo={fits[0]}"], ("env.",)))
        for controller in task.controllers:
            if controller not in seen:
                seen.add(controller)
                found.append(("evaluate", [f"env={name}", f"controller={controller}"], ("controller.",)))
    for algo, spec in LEARNERS.items():
        name = next(
            n for n, t in tasks.load().items() if spec.needs <= t.offers(t.schema()) and t.requires <= spec.needs
        )
        found.append(("train", [f"env={name}", f"algo={algo}"], ("algo.",)))
    found.append(("train", ["env=ring", "algo=ppo"], ("collector.", "protocol.", "")))
    found.append(("evaluate", ["env=ring", "controller=idm"], ("",)))
    found += [("bench", ["env=ring"], ("",)), ("bench_train", [], ("",)), ("curves", [], ("",)), ("compare", [], ("",))]
    found += [("table", [f"env={p.stem}"], ("study.",)) for p in sorted(STUDIES.glob("*.yaml"))]
    return found


def wanted(key: str, prefixes: tuple[str, ...]) -> bool:
    """A key under one of the prefixes; "" means the entry point's own top-level keys."""
    return any(key.startswith(p) for p in prefixes if p) or ("" in prefixes and "." not in key)


def fuzz_jobs() -> list[tuple[str, list[str], list[tuple[str, str, list]]]]:
    """(entry point, base overrides, its fuzzed keys) of every combination that has a numeric key."""
    schema.register(*configs.schemas())
    jobs = []
    with initialize_config_module("experiments.conf", version_base="1.3"):
        for entry, base, prefixes in combinations():
            keys = [leaf for leaf in leaves(compose(entry, overrides=base)) if wanted(leaf[0], prefixes)]
            if keys:
                jobs.append((entry, base, keys))
    return jobs


# Composed at collection, so that each combination is its own test and xdist spreads them out.
JOBS = fuzz_jobs()


def test_the_fuzz_reaches_every_numeric_key():
    keys = {(entry, key) for entry, _, found in JOBS for key, _, _ in found}
    assert len(keys) > 150, f"only {len(keys)} numeric keys found"


JOB_IDS = [f"{entry}:{' '.join(base) or '-'}" for entry, base, _ in JOBS]


@pytest.mark.parametrize(("entry", "base", "found"), JOBS, ids=JOB_IDS)
def test_every_numeric_key_refuses_a_bad_value_in_one_line(
    entry: str, base: list[str], found: list[tuple[str, str, list]]
):
    schema.register(*configs.schemas())
    check = importlib.import_module(f"experiments.{entry}").check
    accepted = []
    for key, kind, value in found:
        for bad in bad_values(kind, value):
            with contextlib.redirect_stdout(io.StringIO()):
                problem = cli.precheck(entry, [*base, f"{key}={bad}"], check)
            if problem is None or "\n" in problem or not problem.strip():
                accepted.append(f"{entry} {' '.join(base)} {key}={bad}: {problem!r}")
    assert not accepted, "\n".join(accepted)
