"""Figures of a run from its bag alone: ``scripts/plot_run.sh BAG [--out DIR]``.

The scenario (for the field's contours and the formation) is read from the
bag's ``swarm_seek`` metadata record, the states from the ground-truth topics.
Writes trajectories.png (trajectories over contours, distance to source and
mean speed) and states.png (x positions, y velocities, speeds per agent).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from field_server.plotting import plot_figures
from swarm_agent import exit_codes
from swarm_runtime.bag_reader import UNFINISHED, BagError, bag_file, bag_scenario, bag_status, ground_truth


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="plot_run.sh", description=__doc__.splitlines()[0])
    parser.add_argument("bag", help="run.mcap (or its directory)")
    parser.add_argument("--out", help="directory for the figures (default: the bag's)")
    opts = parser.parse_args(argv)
    bag = bag_file(opts.bag)
    try:
        scenario = bag_scenario(bag)
        traj = ground_truth(bag, scenario.mission)
        if bag_status(bag) == UNFINISHED:
            print(f"warning: {bag} is unfinished (recorder killed or disk full): plotting what it holds", file=sys.stderr)
    except BagError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return exit_codes.BAD_INPUT
    if len(traj.time) < 2:
        print(f"error: {bag}: fewer than two complete ground-truth steps; nothing to plot", file=sys.stderr)
        return exit_codes.BAD_INPUT
    out = Path(opts.out) if opts.out else bag.parent
    try:
        out.mkdir(parents=True, exist_ok=True)
        plot_figures(scenario, traj, out / "trajectories.png", out / "states.png")
    except OSError as exc:
        print(f"error: writing the figures to {out}: {exc.strerror} ({exc.filename or out})", file=sys.stderr)
        return exit_codes.FAILED
    print(f"wrote {out}/trajectories.png, {out}/states.png")
    return exit_codes.OK


if __name__ == "__main__":
    sys.exit(main())
