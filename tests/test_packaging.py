"""Each ament_python package, built as a wheel (what pip and colcon without --symlink-install
install), ships every module of its source tree."""

from __future__ import annotations

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from conftest import ROOT

PACKAGES = ["swarm_agent", "field_server", "swarm_runtime"]


@pytest.mark.ros
@pytest.mark.parametrize("package", PACKAGES)
def test_the_wheel_holds_every_module_of_the_source_tree(tmp_path: Path, package: str) -> None:
    source = tmp_path / package
    shutil.copytree(ROOT / "src" / package, source, ignore=shutil.ignore_patterns("__pycache__", "*.egg-info", "build"))
    proc = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", str(tmp_path / "dist")]
        + [str(source)],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    (wheel,) = (tmp_path / "dist").glob(f"{package}-*.whl")
    shipped = set(zipfile.ZipFile(wheel).namelist())
    modules = {p.relative_to(source).as_posix() for p in (source / package).rglob("*.py")}
    assert modules, f"no modules under src/{package}/{package}"
    assert sorted(modules - shipped) == []
