"""Command line of the batch simulator: ``simulate_batch SCENARIO --out DIR``.

Validates the scenario first (a bad one: a one-paragraph error, exit 2,
nothing written), runs it, writes DIR/trajectories.npz, DIR/summary.json and
DIR/trajectories.png, and prints the summary.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from swarm_agent.core.errors import ScenarioError
from swarm_agent.core.scenario import load_scenario

EXIT_BAD_INPUT = 2
EXIT_MODEL_RANGE = 4  # the truth left what the model and the messages can represent


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="simulate.sh", description=__doc__.splitlines()[0])
    parser.add_argument("scenario", help="scenario YAML file")
    parser.add_argument("--out", required=True, help="output directory (created)")
    args = parser.parse_args(argv)
    try:
        scenario = load_scenario(args.scenario)
    except ScenarioError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT

    from field_server.batch import run_batch
    from field_server.metrics import summarise, summary_table
    from field_server.plotting import plot_run
    from swarm_agent.core.models import ModelRangeError

    try:
        result = run_batch(scenario)
    except ModelRangeError as exc:
        print(f"error: {scenario.source}: {exc}", file=sys.stderr)
        return EXIT_MODEL_RANGE
    summary = summarise(scenario, result.time, result.positions, result.velocities, result.wall_time_s)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(
        out / "trajectories.npz",
        time=result.time,
        positions=result.positions,
        velocities=result.velocities,
        headings=result.headings,
        gradients=result.gradients,
        gradient_status=result.gradient_status,
        commands=result.commands,
        concentrations=result.concentrations,
    )
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    plot_run(scenario, result.time, result.positions, result.velocities, out / "trajectories.png")
    print(f"batch run of {scenario.name} ({scenario.source}):")
    print(summary_table(summary))
    print(f"wrote {out}/trajectories.npz, summary.json, trajectories.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
