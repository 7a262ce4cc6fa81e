"""Command line of the batch simulator: ``simulate_batch SCENARIO --out DIR``.

Validates the scenario first (a bad one: a one-paragraph error, exit 2,
nothing written), runs it, writes DIR/trajectories.npz (the layout of a ROS
run's, field_server.trajectories), DIR/estimates.npz (gradients, commands,
concentrations), DIR/summary.json, DIR/trajectories.png and DIR/states.png,
and prints the summary. ``--record-every K`` keeps every K-th step (large
swarms: memory and files O(steps / K)); ``--no-figures`` skips the plots.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from swarm_agent import exit_codes
from swarm_agent.core.errors import ScenarioError
from swarm_agent.core.scenario import load_scenario


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="simulate.sh", description=__doc__.splitlines()[0])
    parser.add_argument("scenario", help="scenario YAML file")
    parser.add_argument("--out", required=True, help="output directory (created)")
    parser.add_argument(
        "--record-every",
        type=int,
        default=1,
        metavar="K",
        help="keep every K-th step (and the last) in the outputs and the summary; the run is the same (default 1)",
    )
    parser.add_argument("--no-figures", action="store_true", help="skip trajectories.png and states.png")
    args = parser.parse_args(argv)
    if args.record_every < 1:
        print(f"error: --record-every {args.record_every}: a whole number of steps, at least 1", file=sys.stderr)
        return exit_codes.BAD_INPUT
    try:
        scenario = load_scenario(args.scenario)
    except ScenarioError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return exit_codes.BAD_INPUT

    from field_server.batch import run_batch
    from field_server.metrics import summarise, summary_table
    from field_server.plotting import plot_figures
    from swarm_agent.core.models import ModelRangeError

    try:
        result = run_batch(scenario, record_every=args.record_every)
    except ModelRangeError as exc:
        print(f"error: {scenario.source}: {exc}", file=sys.stderr)
        return exit_codes.MODEL_RANGE
    summary = summarise(scenario, result.time, result.positions, result.velocities, result.wall_time_s)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    result.trajectories().save(out / "trajectories.npz")
    result.save_estimates(out / "estimates.npz")
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    if not args.no_figures:
        plot_figures(scenario, result.trajectories(), out / "trajectories.png", out / "states.png")
    print(f"batch run of {scenario.name} ({scenario.source}):")
    print(summary_table(summary))
    figures = "" if args.no_figures else ", trajectories.png, states.png"
    print(f"wrote {out}/trajectories.npz, estimates.npz, summary.json{figures}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
