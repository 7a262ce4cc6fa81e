"""Benchmark of the ROS runtime and the run summary: ``scripts/bench.sh [--out bench.json] [--only PART]``.

Measures, through scripts/run_swarm.sh (recorder included, as in every run):
- lockstep control steps per second with 7 agents (the default scenario)
  and with 20 agents (a 4 x 5 grid formation, grid graph), each with the
  agents following /clock (use_sim_time, the default) and without
  (--no-sim-time);
- in real time, 7 agents at 100 Hz and 20 at 50 Hz: the measurement-to-command
  latency (p50, p99) the simulator sees and the fraction of measurements no
  command answered (missed steps);
- per process kind, CPU (% of one core, averaged over the run) and the
  largest resident memory (of this benchmark's own runs only);
- ``summary``: wall time and peak resident memory of the run summary
  (field_server.metrics.summarise) of a 1000-agent, 20-s run at 0.01 s
  (2001 steps of a 25 x 40 grid swarm drifting with noise), in a process of
  its own.
Prints a table and writes the figures as JSON.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[3]
KINDS = {"swarm_agent.agent_node": "agent", "field_server.simulator_node": "simulator", "swarm_runtime.recorder_node": "recorder"}
CLOCK_TICKS = os.sysconf("SC_CLK_TCK")
PAGE = os.sysconf("SC_PAGE_SIZE")


def grid_scenario(rows: int = 4, cols: int = 5, spacing: float = 6.0) -> dict:
    """The default scenario with rows x cols agents on a grid, linked to their grid neighbours."""
    data = yaml.safe_load((ROOT / "scenarios" / "default.yaml").read_text())
    ids = {(r, c): r * cols + c + 1 for r in range(rows) for c in range(cols)}
    offsets = [[c * spacing, r * spacing] for r in range(rows) for c in range(cols)]
    edges = [[ids[r, c], ids[r, c + 1]] for r in range(rows) for c in range(cols - 1)]
    edges += [[ids[r, c], ids[r + 1, c]] for r in range(rows - 1) for c in range(cols)]
    n = rows * cols
    data.update(
        name=f"bench_grid_{n}",
        agents={"model": "double_integrator", "initial_positions": [[0.5 * x, 0.5 * y] for x, y in offsets]},
        formation={"offsets": offsets},
        graph={"edges": edges},
        noise={"position_variance": 0.23, "concentration_variance": 0.25},
    )
    return data


def _sample(pid: int) -> tuple[float, int] | None:
    """(CPU seconds, resident bytes) of a process, or None if it is gone."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        rss_pages = int(Path(f"/proc/{pid}/statm").read_text().split()[1])
    except (OSError, IndexError):
        return None
    return (int(fields[11]) + int(fields[12])) / CLOCK_TICKS, rss_pages * PAGE


def _node_processes(marker: str) -> dict[int, str]:
    """The swarm processes whose command line holds ``marker`` (this benchmark's scenario file)."""
    out = subprocess.run(["ps", "-ww", "-eo", "pid,args"], capture_output=True, text=True).stdout
    procs = {}
    for line in out.splitlines()[1:]:
        pid, _, args = line.strip().partition(" ")
        for module, kind in KINDS.items():
            if module in args and marker in args:
                procs[int(pid)] = kind
    return procs


SUMMARY_CODE = """
import json, resource, sys, time
import numpy as np
from swarm_agent.core.scenario import scenario_from_dict
from field_server.metrics import summarise
scenario = scenario_from_dict(json.loads(sys.argv[1]))
steps, n = scenario.steps, scenario.n_agents
rng = np.random.default_rng(0)
time_s = np.arange(steps + 1) * scenario.mission.control_period_s
drift = np.cumsum(rng.normal(0.0, 0.05, (steps + 1, 1, 2)), axis=0)
positions = np.array(scenario.mission.offsets)[None] + drift + rng.normal(0.0, 0.3, (steps + 1, n, 2))
velocities = np.gradient(positions, scenario.mission.control_period_s, axis=0)
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
started = time.perf_counter()
summarise(scenario, time_s, positions, velocities, 1.0)
wall = time.perf_counter() - started
print(json.dumps({"agents": n, "steps": steps, "wall_s": round(wall, 2),
                  "trajectories_mb": round(positions.nbytes * 2 / 2**20, 1),
                  "peak_rss_mb_before": round(before / 1024, 1),
                  "peak_rss_mb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1)}))
"""


def summary_benchmark(rows: int = 25, cols: int = 40, duration_s: float = 20.0) -> dict:
    """Time and peak memory of summarise() for a rows x cols swarm, in a fresh process."""
    scenario = dict(grid_scenario(rows, cols), duration_s=duration_s, control_period_s=0.01)
    proc = subprocess.run(
        [sys.executable, "-c", SUMMARY_CODE, json.dumps(scenario)], capture_output=True, text=True, env=dict(os.environ)
    )
    if proc.returncode != 0:
        raise RuntimeError(f"summary benchmark failed: {proc.stderr.strip()}")
    return json.loads(proc.stdout)


def measured_run(scenario: dict, workdir: Path, *args: str) -> dict:
    """Run a scenario through run_swarm.sh while sampling its processes' CPU and memory."""
    path = workdir / f"{scenario['name']}.yaml"
    path.write_text(yaml.safe_dump(scenario))
    out = workdir / scenario["name"]
    proc = subprocess.Popen(
        [str(ROOT / "scripts" / "run_swarm.sh"), str(path), "--out", str(out), *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    first: dict[int, tuple[float, float]] = {}  # pid -> (wall, cpu) at first sight
    last: dict[int, tuple[float, float, int]] = {}  # pid -> (wall, cpu, max rss)
    kinds: dict[int, str] = {}
    while proc.poll() is None:
        for pid, kind in _node_processes(str(path)).items():
            sample = _sample(pid)
            if sample is None:
                continue
            now = time.monotonic()
            kinds[pid] = kind
            first.setdefault(pid, (now, sample[0]))
            rss = max(sample[1], last.get(pid, (0, 0, 0))[2])
            last[pid] = (now, sample[0], rss)
        time.sleep(0.25)
    _, stderr = proc.communicate()
    if proc.returncode != 0:
        raise RuntimeError(f"{scenario['name']}: run_swarm.sh failed: {stderr.strip()}")
    final = json.loads((out / "logs" / "progress.json").read_text())
    per_kind: dict[str, dict] = {}
    for pid, kind in kinds.items():
        (w0, c0), (w1, c1, rss) = first[pid], last[pid]
        entry = per_kind.setdefault(kind, {"processes": 0, "cpu_percent": [], "rss_mb": []})
        entry["processes"] += 1
        entry["cpu_percent"].append(100.0 * (c1 - c0) / (w1 - w0) if w1 > w0 else 0.0)
        entry["rss_mb"].append(rss / 2**20)
    resources = {
        k: {
            "processes": v["processes"],
            "cpu_percent_mean": round(sum(v["cpu_percent"]) / len(v["cpu_percent"]), 1),
            "rss_mb_max": round(max(v["rss_mb"]), 1),
        }
        for k, v in per_kind.items()
    }
    return {"final": final, "resources": resources}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="bench.sh", description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="bench.json")
    parser.add_argument("--seconds", type=float, default=20.0, help="simulated seconds of each lockstep run")
    parser.add_argument("--only", choices=("runtime", "summary"), help="run one part (default: both)")
    opts = parser.parse_args(argv)
    results: dict = {"machine": {"cpus": os.cpu_count()}}
    if opts.only in (None, "runtime"):
        results.update(runtime_benchmark(opts.seconds))
    if opts.only in (None, "summary"):
        figures = summary_benchmark()
        results["summary"] = {"1000_agents_20s": figures}
        print(
            f"summary of {figures['agents']} agents x {figures['steps']} steps: {figures['wall_s']:.1f} s, "
            f"peak {figures['peak_rss_mb']:.0f} MB resident",
            flush=True,
        )
    Path(opts.out).write_text(json.dumps(results, indent=2) + "\n")
    print(json.dumps(results, indent=2))
    print(f"wrote {opts.out}")
    return 0


def runtime_benchmark(seconds: float) -> dict:
    """Lockstep steps/s (7 and 20 agents, with and without /clock) and real-time latency at 100 Hz."""
    default = yaml.safe_load((ROOT / "scenarios" / "default.yaml").read_text())
    results: dict = {"lockstep": {}, "realtime": {}}
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        for label, scenario in (("7_agents", default), ("20_agents", grid_scenario())):
            for clock, args in (("", ()), ("_no_sim_time", ("--no-sim-time",))):
                name = f"{label}{clock}"
                run = measured_run(dict(scenario, duration_s=seconds, name=f"bench_{name}"), work, *args)
                results["lockstep"][name] = {"steps_per_s": run["final"].get("steps_per_s"), "resources": run["resources"]}
                print(f"lockstep {name}: {run['final'].get('steps_per_s', 0):.1f} steps/s", flush=True)
        for label, base, period in (("7_agents_100hz", default, 0.01), ("20_agents_50hz", grid_scenario(), 0.02)):
            rt = dict(base, duration_s=10.0, control_period_s=period, name=f"bench_realtime_{label}")
            run = measured_run(rt, work, "--realtime")
            f = run["final"]
            results["realtime"][label] = {
                "latency_p50_ms": f.get("latency_p50_ms"),
                "latency_p99_ms": f.get("latency_p99_ms"),
                "latency_samples": f.get("latency_samples"),
                "missed_fraction": f.get("missed_fraction"),
                "realtime_factor": f.get("realtime_factor"),
                "resources": run["resources"],
            }
            print(
                f"real time {label}: latency p50 {f.get('latency_p50_ms', 0):.2f} ms, p99 {f.get('latency_p99_ms', 0):.2f} ms, "
                f"missed {100 * (f.get('missed_fraction') or 0):.2f} % of the steps",
                flush=True,
            )
    return results


if __name__ == "__main__":
    sys.exit(main())
