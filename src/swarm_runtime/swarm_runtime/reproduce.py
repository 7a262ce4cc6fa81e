"""Reproducing the thesis' experiments through the ROS swarm: ``scripts/reproduce_thesis.sh [--quick]``.

Every experiment is a scenario of scenarios/thesis/ run by run_swarm.sh
(lockstep); its claim is checked on the run's summary and bag. The report
(``results.md``: thesis claim, our measurement, whether it holds) and the
figures (made from the bags) go to ``--out`` (default docs/, with figures
under docs/figures/). ``--quick`` runs shortened variants (the formation
starts near its goal and runs for fewer seconds) that check the same claims;
its default ``--out`` is runs/thesis_quick/ (the committed docs/ hold the
full run's numbers). ``--batch`` runs them in the batch simulator instead
(which the lockstep ROS run equals); the test suite runs ``--quick --batch``
and one experiment through ROS.

An experiment may run its scenario several times with changes (its
variants: an estimator, a filter, a formation scale) and judge the claim
on all of them. Covered: Chs. 2 to 7. The report also carries the Ch. 3
filter analysis (bandwidths, Fig. 3.1) and the baselines the thesis argues
against (true gradient, centralised least squares; batch simulator, which
the lockstep ROS run equals), see ``baselines.py``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from swarm_runtime.reproduction.report import write_report
from swarm_runtime.reproduction.runner import ROOT, run_experiments


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="reproduce_thesis.sh", description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="shortened variants checking the same claims")
    parser.add_argument("--out", help="where results.md and figures/ go (default docs/; with --quick runs/thesis_quick/)")
    parser.add_argument(
        "--batch", action="store_true", help="in the batch simulator (which the lockstep ROS run equals), not through ROS"
    )
    parser.add_argument("--only", nargs="+", help="only these experiments (their rows replace those of an existing report)")
    opts = parser.parse_args(argv)
    out = Path(opts.out) if opts.out else ROOT / ("runs/thesis_quick" if opts.quick else "docs")
    where = "the batch simulator" if opts.batch else "the ROS swarm"
    print(f"reproduce_thesis: {'quick' if opts.quick else 'full'} run through {where}; the report and figures go to {out}")
    rows = run_experiments(out, opts.quick, opts.only, batch=opts.batch)
    report = write_report(rows, out, opts.quick, keep_others=bool(opts.only), batch=opts.batch)
    failed = [exp.name for exp, outcome in rows if not outcome.holds]
    for exp, outcome in rows:
        print(f"  {'ok  ' if outcome.holds else 'FAIL'} {exp.name}: {outcome.measured}")
    print(f"wrote {report}" + (f"; claims not holding: {failed}" if failed else "; every claim holds"))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
