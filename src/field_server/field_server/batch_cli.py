"""Command line of the batch simulator: ``simulate_batch SCENARIO --out DIR``.

Validates the scenario first (a bad one: a one-paragraph error, exit 2,
nothing written), runs it, writes DIR/trajectories.npz (the layout of a ROS
run's, field_server.trajectories), DIR/estimates.npz (gradients, commands,
concentrations), DIR/summary.json, DIR/trajectories.png and DIR/states.png,
and prints the summary. ``--record-every K`` keeps every K-th step (large
swarms: memory and files O(steps / K)); by default K is the smallest that
keeps at most RECORDED_AGENT_STEPS agent-steps (about 250 MB of
trajectories; 1 for every shipped scenario but the 1000-agent one), and the
run says so; ``--no-figures`` skips the plots.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from swarm_agent import exit_codes
from swarm_agent.core.errors import ScenarioError
from swarm_agent.core.scenario import load_scenario

RECORDED_AGENT_STEPS = 2_000_000  # the default record interval keeps at most this many (agent, step) rows (~120 B each)


def default_record_every(steps: int, n_agents: int) -> int:
    """The smallest interval K that keeps at most RECORDED_AGENT_STEPS recorded agent-steps."""
    return max(1, math.ceil(steps * n_agents / RECORDED_AGENT_STEPS))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="simulate.sh", description=__doc__.splitlines()[0])
    parser.add_argument("scenario", help="scenario YAML file")
    parser.add_argument("--out", required=True, help="output directory (created)")
    parser.add_argument(
        "--record-every",
        type=int,
        metavar="K",
        help="keep every K-th step (and the last) in the outputs and the summary; the run is the same "
        f"(default: 1, or for large runs the smallest K that keeps {RECORDED_AGENT_STEPS:.0e} agent-steps)",
    )
    parser.add_argument("--no-figures", action="store_true", help="skip trajectories.png and states.png")
    args = parser.parse_args(argv)
    if args.record_every is not None and args.record_every < 1:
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

    record_every = args.record_every
    if record_every is None:
        record_every = default_record_every(scenario.steps, scenario.n_agents)
        if record_every > 1:
            print(
                f"recording every {record_every}-th step ({scenario.n_agents} agents x {scenario.steps} steps; "
                "--record-every 1 keeps every step)"
            )
    try:
        result = run_batch(scenario, record_every=record_every)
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
