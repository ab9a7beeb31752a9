"""The controller's side never reaches into the simulation (issue 16, DESIGN.md §4.2).

Ground truth stays on the simulation's side: the packages that decide what the robot does
(tasks, the stack, solvers, limits, perception, rules, walking, the estimator, balance, the
robot port and the robot model) import nothing of ``runtime.sim``, not even for type checking.
Only the code that builds a run's backend (``runtime.engine``) does. Checked by parsing every
module's imports, so a new module is covered the day it is added.
"""

import ast
from pathlib import Path

import pytest

RUNTIME = Path(__file__).resolve().parents[2] / "runtime"
CONTROLLER_SIDE = (
    "tasks",
    "stack",
    "solvers",
    "limits",
    "perception",
    "rules",
    "walking",
    "estimation",
    "balance",
    "port",
    "robots",
)


def imported_modules(path: Path, root: Path = RUNTIME.parent) -> list[tuple[int, str]]:
    """(line, module) of every import in a file under ``root``, relative imports resolved."""
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    package = ".".join(path.relative_to(root).with_suffix("").parts[:-1])
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            module = node.module or ""
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                module = ".".join([*base, module] if module else base)
            out.append((node.lineno, module))
            out += [(node.lineno, f"{module}.{alias.name}") for alias in node.names]
    return out


def _reaches_sim(module: str) -> bool:
    return module == "runtime.sim" or module.startswith("runtime.sim.")


@pytest.mark.parametrize("package", CONTROLLER_SIDE)
def test_the_controllers_side_imports_nothing_of_the_simulation(package):
    files = sorted((RUNTIME / package).rglob("*.py"))
    assert files, f"runtime/{package} has no modules"
    bad = [
        f"{f.relative_to(RUNTIME.parent)}:{line}: {module}"
        for f in files
        for line, module in imported_modules(f)
        if _reaches_sim(module)
    ]
    assert not bad, "the controller's side imports the simulation:\n" + "\n".join(bad)


def test_the_import_parser_sees_every_form_of_import(tmp_path):
    """The check would catch ``import runtime.sim``, ``from runtime.sim.x import y``, ``from
    runtime import sim``, a relative ``from ..sim import y`` and one under TYPE_CHECKING."""
    package = tmp_path / "runtime" / "tasks"
    package.mkdir(parents=True)
    module = package / "probe.py"
    module.write_text(
        "import runtime.sim\n"
        "from runtime.sim.world import World\n"
        "from runtime import sim\n"
        "from ..sim import views\n"
        "from typing import TYPE_CHECKING\n"
        "if TYPE_CHECKING:\n"
        "    from runtime.sim.simulation import Simulation\n",
        encoding="utf-8",
    )
    found = [line for line, m in imported_modules(module, tmp_path) if _reaches_sim(m)]
    assert sorted(set(found)) == [1, 2, 3, 4, 7]
