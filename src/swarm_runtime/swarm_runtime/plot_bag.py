"""Figures of a run from its bag alone: ``scripts/plot_run.sh BAG [--out DIR] [--animate ...]``.

The scenario (for the field's contours and the formation) is read from the
bag's ``swarm_seek`` metadata record, the states from the ground-truth topics.
Writes trajectories.png (trajectories over contours, distance to source and
mean speed) and states.png (x positions, y velocities, speeds per agent);
with ``--animate`` an animation instead, run.gif (or run.mp4 with
``--format mp4``, which needs ffmpeg), with a progress bar on stderr.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from field_server.plotting import ANIMATION_FORMATS, AnimationError, animate_run, plot_figures
from field_server.trajectories import Trajectories
from swarm_agent import exit_codes
from swarm_agent.core.scenario import Scenario
from swarm_runtime.bag_reader import UNFINISHED, BagError, bag_file, bag_scenario, bag_status, ground_truth


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="plot_run.sh", description=__doc__.splitlines()[0])
    parser.add_argument("bag", help="run.mcap (or its directory)")
    parser.add_argument("--out", help="directory for the figures (default: the bag's)")
    parser.add_argument("--animate", action="store_true", help="write an animation of the run instead of the figures")
    parser.add_argument("--format", choices=ANIMATION_FORMATS, default="gif", help="the animation's format (mp4 needs ffmpeg)")
    parser.add_argument("--fps", type=int, default=15, help="frames per second of the animation (default %(default)s)")
    parser.add_argument(
        "--length", type=float, default=15.0, metavar="S", help="the animation's length [s] (default %(default)s)"
    )
    opts = parser.parse_args(argv)
    if not (1 <= opts.fps <= 60 and 1.0 <= opts.length <= 600.0):
        print(f"error: --fps {opts.fps} --length {opts.length:g}: 1..60 frames/s, 1..600 s", file=sys.stderr)
        return exit_codes.BAD_INPUT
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
    if opts.animate:
        return animate(scenario, traj, out / f"run.{opts.format}", opts.fps, opts.length)
    try:
        out.mkdir(parents=True, exist_ok=True)
        plot_figures(scenario, traj, out / "trajectories.png", out / "states.png")
    except OSError as exc:
        print(f"error: writing the figures to {out}: {exc.strerror} ({exc.filename or out})", file=sys.stderr)
        return exit_codes.FAILED
    print(f"wrote {out}/trajectories.png, {out}/states.png")
    return exit_codes.OK


def show_progress(frame: int, frames: int) -> None:
    """A progress bar on stderr, redrawn when it grows (30 steps)."""
    done = (frame + 1) * 30 // frames
    if frame and done == frame * 30 // frames:
        return
    print(f"\ranimating [{'#' * done}{' ' * (30 - done)}] {frame + 1}/{frames} frames", end="", file=sys.stderr, flush=True)


def animate(scenario: Scenario, traj: Trajectories, path: Path, fps: int, length_s: float) -> int:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        frames = animate_run(scenario, traj, path, fps, length_s, show_progress)
    except AnimationError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return exit_codes.BAD_INPUT
    except OSError as exc:
        print(f"\nerror: writing {path}: {exc.strerror} ({exc.filename or path})", file=sys.stderr)
        return exit_codes.FAILED
    print(file=sys.stderr)
    print(f"wrote {path} ({frames} frames at {fps} frames/s)")
    return exit_codes.OK


if __name__ == "__main__":
    sys.exit(main())
