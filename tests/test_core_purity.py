"""The core and the batch simulator import no rclpy (a real robot's agents and
the batch reference must not need ROS), swarm_agent never imports field_server,
and no modules of src/ import each other in a circle."""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ROOT

CORE_MODULES = [
    "swarm_agent.core.graph",
    "swarm_agent.core.gradient",
    "swarm_agent.core.consensus",
    "swarm_agent.core.control",
    "swarm_agent.core.dynamics",
    "swarm_agent.core.sampled_data",
    "swarm_agent.core.scenario",
    "swarm_agent.core.step",
    "swarm_agent.core.agent",
    "field_server.fields",
    "field_server.batch",
    "field_server.metrics",
]


@pytest.mark.ros
def test_core_does_not_import_rclpy() -> None:
    code = "import sys\n" + "".join(f"import {m}\n" for m in CORE_MODULES) + "print('rclpy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_swarm_agent_never_imports_field_server() -> None:
    offenders = []
    for path in (ROOT / "src" / "swarm_agent").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module]
            offenders += [f"{path}: {n}" for n in names if n.split(".")[0] == "field_server"]
    assert offenders == []


def test_only_plotting_imports_matplotlib() -> None:
    importers = [
        p.name for p in (ROOT / "src").rglob("*.py") if "import matplotlib" in p.read_text() or "from matplotlib" in p.read_text()
    ]
    assert importers == ["plotting.py"]


PACKAGES = {"swarm_agent", "field_server", "swarm_runtime"}


def _module_files() -> dict[str, Path]:
    files = {}
    for package in PACKAGES:
        for path in (ROOT / "src" / package / package).rglob("*.py"):
            parts = path.relative_to(ROOT / "src" / package).with_suffix("").parts
            files[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return files


def _runtime_imports(path: Path, modules: set[str]) -> set[str]:
    """The project's modules a module imports when it is imported (imports under ``if TYPE_CHECKING:`` and inside
    functions aside; ``from package import module`` counts as importing the package's module)."""
    found: set[str] = set()

    def visit(body: list[ast.stmt]) -> None:
        for node in body:
            if isinstance(node, ast.If):
                if "TYPE_CHECKING" not in ast.unparse(node.test):
                    visit(node.body)
                    visit(node.orelse)
            elif isinstance(node, ast.Try):
                visit(node.body)
                for handler in node.handlers:
                    visit(handler.body)
            elif isinstance(node, ast.Import):
                found.update(a.name for a in node.names)
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                found.add(node.module)
                found.update(f"{node.module}.{a.name}" for a in node.names)

    visit(ast.parse(path.read_text()).body)
    resolved = set()
    for name in found:
        while name and name not in modules:
            name = name.rpartition(".")[0]
        if name:
            resolved.add(name)
    return resolved


def test_no_modules_of_src_import_each_other_in_a_circle() -> None:
    files = _module_files()
    graph = {m: _runtime_imports(p, set(files)) - {m} for m, p in files.items()}
    circles = []
    for start in graph:  # a path from a module's imports back to itself
        seen, frontier = set(), set(graph[start])
        while frontier:
            if start in frontier:
                circles.append(start)
                break
            seen |= frontier
            frontier = {n for m in frontier for n in graph[m]} - seen
    assert circles == [], f"modules on an import circle: {sorted(circles)}"
