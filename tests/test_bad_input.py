"""Bad input, as a table: every scenario file that is not valid gets one line naming the problem
and exit 2 from the launcher, fast and in bounded memory, and nothing starts."""

from __future__ import annotations

import copy
import resource
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
import yaml

from conftest import SCENARIOS, stray_node_processes

pytestmark = pytest.mark.ros
DEFAULT = yaml.safe_load((SCENARIOS / "default.yaml").read_text())
MEMORY_LIMIT = 3 * 2**30  # address space of the launcher process [bytes]
TIME_LIMIT_S = 30.0


def edited(change: Callable[[dict], Any]) -> bytes:
    data = copy.deepcopy(DEFAULT)
    change(data)
    return yaml.safe_dump(data).encode()


def nested(depth: int) -> bytes:
    return b"name: x\ndescription: " + b"[" * depth + b"]" * depth + b"\n"


LAUGHS = b'a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n' + b"".join(
    f"{chr(98 + k)}: &{chr(98 + k)} [{','.join(['*' + chr(97 + k)] * 9)}]\n".encode() for k in range(9)
)

# case -> (file bytes, a phrase the one error line must hold)
CASES = {
    "not_utf8": (b"name: caf\xe9\n" + yaml.safe_dump(DEFAULT).encode(), "UTF-8"),
    "utf8_bom": (b"\xef\xbb\xbf" + yaml.safe_dump(DEFAULT).encode(), "byte-order mark"),
    "utf16": (yaml.safe_dump(DEFAULT).encode("utf-16"), "UTF-8"),
    "random_bytes": (bytes(range(256)) * 8, "UTF-8"),
    "empty": (b"", "empty"),
    "nul_byte": (yaml.safe_dump(DEFAULT).encode().replace(b"name: ", b"name: a\0", 1), "#x0000"),
    "a_list": (b"- 1\n- 2\n", "mapping"),
    "broken_yaml": (b"name: x\nagents: [unclosed\n", "not valid YAML"),
    "nested_100k_deep": (nested(100_000), "nested"),
    "billion_laughs": (LAUGHS, "aliases"),
    "too_large": (b"# " + b"x" * (50 * 2**20) + b"\n" + yaml.safe_dump(DEFAULT).encode(), "limit"),
    "duplicate_key": (b"name: a\n" + yaml.safe_dump(DEFAULT).encode(), "duplicate key"),
    "huge_name": (edited(lambda d: d.update(name="n" * 2**20)), "limit"),  # the file size limit comes first
    "long_name": (edited(lambda d: d.update(name="n" * 200_000)), "name"),
    "name_with_newline": (edited(lambda d: d.update(name="a\nb")), "name"),
    "duration_1e308": (edited(lambda d: d.update(duration_s=1e308)), "duration_s"),
    "duration_1e9": (edited(lambda d: d.update(duration_s=1e9)), "steps"),
    "period_1e-9": (edited(lambda d: d.update(control_period_s=1e-9)), "steps"),
    "nan_duration": (yaml.safe_dump(DEFAULT).encode().replace(b"duration_s: 300", b"duration_s: .nan"), "finite"),
    "position_1e300": (edited(lambda d: d["agents"]["initial_positions"][0].__setitem__(0, 1e300)), "initial_positions"),
    "velocity_1e300": (
        edited(lambda d: d["agents"].update(initial_velocities=[[1e300, 0.0]] + [[0.0, 0.0] for _ in range(6)])),
        "initial_velocities",
    ),
    "offset_inf": (edited(lambda d: d["formation"]["offsets"][1].__setitem__(0, float("inf"))), "offsets"),
    "disturbance_1e300": (
        edited(lambda d: d.update(disturbances=[{"time_s": 1.0, "agents": [1], "displacement": [1e300, 0.0]}])),
        "displacement",
    ),
    "amplitude_1e300": (
        edited(lambda d: d.update(field={"components": [{"amplitude": 1e300, "center": [40, 80], "sigma": [30, 30]}]})),
        "amplitude",
    ),
    "sigma_1e-300": (
        edited(lambda d: d.update(field={"components": [{"amplitude": 1.0, "center": [40, 80], "sigma": [1e-300, 30]}]})),
        "sigma",
    ),
    "gain_1e300": (edited(lambda d: d["controller"].update(k_t=1e300)), "k_t"),
    "seed_negative": (edited(lambda d: d.update(seed=-1)), "seed"),
    "seed_huge": (edited(lambda d: d.update(seed=2**70)), "seed"),
    "duplicate_edge": (edited(lambda d: d.update(graph={"edges": [[1, 2], [2, 1], [1, 3], [2, 3], [3, 4]]})), "edge"),
    "headings_for_double_integrators": (
        edited(lambda d: d["agents"].update(initial_headings_deg=[0] * 7)),
        "initial_headings_deg",
    ),
    "velocities_for_single_integrators": (
        yaml.safe_dump(
            dict(
                yaml.safe_load((SCENARIOS / "single_integrator.yaml").read_text()),
                agents={
                    "model": "single_integrator",
                    "initial_positions": DEFAULT["agents"]["initial_positions"],
                    "initial_velocities": [[1.0, 0.0] for _ in range(7)],
                },
            )
        ).encode(),
        "initial_velocities",
    ),
    "string_for_number": (edited(lambda d: d["controller"].update(k_f="four")), "k_f"),
    "bool_for_number": (edited(lambda d: d.update(duration_s=True)), "duration_s"),
    "variance_list_too_short": (edited(lambda d: d["noise"].update(position_variance=[0.1, 0.2])), "position_variance"),
    "agent_id_bool_in_disturbance": (
        edited(lambda d: d.update(disturbances=[{"time_s": 1.0, "agents": [True], "displacement": [1.0, 0.0]}])),
        "agents",
    ),
}


def limit_memory() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))


@pytest.mark.parametrize("case", list(CASES))
def test_a_bad_scenario_is_one_line_and_exit_2_fast_in_bounded_memory(tmp_path: Path, case: str) -> None:
    content, phrase = CASES[case]
    scenario = tmp_path / "bad.yaml"
    scenario.write_bytes(content)
    started = time.monotonic()
    proc = subprocess.run(
        [sys.executable, "-m", "swarm_runtime.launcher", str(scenario), "--out", str(tmp_path / "run")],
        capture_output=True,
        text=True,
        errors="replace",
        timeout=TIME_LIMIT_S * 2,
        preexec_fn=limit_memory,
    )
    elapsed = time.monotonic() - started
    assert proc.returncode == 2, proc.stderr[-3000:]
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), proc.stderr[-3000:]
    assert len(lines[0]) < 1000, "the error line must stay readable"
    assert phrase.lower() in lines[0].lower(), lines[0]
    assert elapsed < TIME_LIMIT_S, f"{elapsed:.1f} s"
    assert not (tmp_path / "run").exists()
    assert stray_node_processes() == []
