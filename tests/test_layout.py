"""The rules of the rooms (DESIGN.md): one dispatch, the task registry; generic modules that name no task.

Each check reads the source with ``ast`` and fails naming the file and line of a violation.
"""

from __future__ import annotations

import ast
from pathlib import Path

from experiments import tasks

ROOT = Path(__file__).resolve().parents[1]
EXPERIMENTS = ROOT / "experiments"
TASKS = EXPERIMENTS / "tasks"
GENERIC = ["cli.py", "schema.py", "plots.py", "learned.py", "recording"]  # never import tasks/ or studies/
PACKAGES = ("sumo_nets", "controllers", "robots", "marl")


def sources(*roots: Path, skip: Path | None = None) -> list[Path]:
    files = [p for root in roots for p in ([root] if root.is_file() else sorted(root.rglob("*.py")))]
    return [p for p in files if skip is None or skip not in p.parents]


def where(path: Path, node: ast.AST) -> str:
    return f"{path.relative_to(ROOT)}:{node.lineno}"


def imported(tree: ast.AST) -> list[tuple[ast.AST, str]]:
    """Every module an import statement names (in functions too), with the statement."""
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(node, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module:
            out.append((node, node.module))
            out += [(node, f"{node.module}.{alias.name}") for alias in node.names]
    return out


def strings(node: ast.AST) -> list[str]:
    """The string constants of a comparison operand (a tuple or list of them included)."""
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return [node.value]
    if isinstance(node, ast.Tuple | ast.List | ast.Set):
        return [s for item in node.elts for s in strings(item)]
    return []


def test_no_env_name_comparison_outside_the_task_modules():
    names = set(tasks.load())
    found = []
    for path in sources(EXPERIMENTS, skip=TASKS):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Compare):
                operands = [node.left, *node.comparators]
                hits = {s for operand in operands for s in strings(operand)} & names
                if hits:
                    found.append(f"{where(path, node)} compares with {sorted(hits)}")
    assert not found, "env names compared outside experiments/tasks/:\n" + "\n".join(found)


def test_no_isinstance_on_an_env_schema_outside_the_task_modules():
    schemas = {task.schema.__name__ for task in tasks.load().values()}
    found = []
    for path in sources(EXPERIMENTS, skip=TASKS):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "isinstance" and len(node.args) == 2:
                named = {n.id for n in ast.walk(node.args[1]) if isinstance(n, ast.Name)}
                named |= {n.attr for n in ast.walk(node.args[1]) if isinstance(n, ast.Attribute)}
                if named & schemas or any(n.endswith("EnvSchema") for n in named):
                    found.append(f"{where(path, node)} isinstance on {sorted(named)}")
    assert not found, "env schema dispatch outside experiments/tasks/:\n" + "\n".join(found)


def test_generic_modules_import_no_task_and_no_study():
    found = []
    for path in sources(*(EXPERIMENTS / name for name in GENERIC)):
        for node, module in imported(ast.parse(path.read_text())):
            if module.startswith(("experiments.tasks", "experiments.studies")):
                found.append(f"{where(path, node)} imports {module}")
    assert not found, "generic modules must be handed the task's parts:\n" + "\n".join(found)


def test_nothing_imports_a_study():
    studies = EXPERIMENTS / "studies"
    found = []
    for path in sources(EXPERIMENTS, *(ROOT / p for p in PACKAGES), skip=studies):
        for node, module in imported(ast.parse(path.read_text())):
            if module.startswith("experiments.studies"):
                found.append(f"{where(path, node)} imports {module}")
    assert not found, "studies are leaves (experiments.table loads one by name):\n" + "\n".join(found)


def test_matplotlib_backend_is_chosen_in_one_place():
    found = [
        where(path, node)
        for path in sources(EXPERIMENTS, *(ROOT / p for p in PACKAGES))
        for node in ast.walk(ast.parse(path.read_text()))
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr == "use"
        if getattr(node.func.value, "id", None) == "matplotlib"
    ]
    assert len(found) == 1 and found[0].startswith("experiments/plots.py:"), found


def test_the_packages_import_one_way():
    """sumo_nets, robots and marl import none of each other nor experiments; all may import controllers.errors."""
    found = []
    for package in PACKAGES:
        others = [p for p in (*PACKAGES, "experiments") if p != package]
        for path in sources(ROOT / package):
            for node, module in imported(ast.parse(path.read_text())):
                top = module.split(".")[0]
                if top in others and not module.startswith("controllers.errors"):
                    found.append(f"{where(path, node)} imports {module}")
    assert not found, "\n".join(found)
