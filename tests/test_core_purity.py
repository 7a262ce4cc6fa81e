"""The core and the batch simulator import no rclpy (a real robot's agents and
the batch reference must not need ROS), and swarm_agent never imports field_server."""

import ast
import subprocess
import sys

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
