"""The checks that judge a thesis claim on the measurements of its runs.

A check takes the measurements per variant label (summary.json plus the
experiment's own measurements) and returns an Outcome: what was measured,
and whether the claim holds. A check that finds none of the runs it judges
does not hold.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

# Noisy normalised gradients disagree between agents, so their mean (what moves the centroid) is shorter
# than 1: with the Ch. 5 noise the swarm travels about 15 % below k_T x ramp gain (noise-free: about 5 %).
SPEED_TOLERANCE_QUADROTOR = 0.25
LEVEL_SPEED_TOLERANCE = 0.15

Check = Callable[[dict[str, dict]], "Outcome"]


@dataclass(frozen=True)
class Outcome:
    measured: str
    holds: bool


def no_run(which: str) -> Outcome:
    return Outcome(f"no run of {which} was measured: the claim cannot be judged", False)


def single(check: Callable[[dict], Outcome]) -> Check:
    """A check of an experiment with one run (the variant labelled "")."""
    return lambda runs: check(runs[""]) if "" in runs else no_run("the experiment")


def reaches_source(limit_m: float, formation_m: float) -> Callable[[dict], Outcome]:
    def check(s: dict) -> Outcome:
        d, f = s["final_distance_to_source"], s["formation_rms_error"]
        return Outcome(f"centroid {d:.2f} m from the source, formation RMS error {f:.2f} m", d < limit_m and f < formation_m)

    return check


def formation_only(s: dict) -> Outcome:
    f = s["formation_rms_error"]
    return Outcome(f"formation RMS error {f:.3f} m (min inter-agent distance {s['min_interagent_distance']:.2f} m)", f < 0.1)


def avoids(with_obstacles: bool, seeks: bool) -> Callable[[dict], Outcome]:
    def check(s: dict) -> Outcome:
        radius = s["avoidance_radius"]
        ok = s["min_interagent_distance"] > radius
        text = f"min inter-agent distance {s['min_interagent_distance']:.2f} m (avoidance radius {radius} m)"
        if with_obstacles:
            ok &= s["min_obstacle_clearance"] > radius
            text += f", min obstacle clearance {s['min_obstacle_clearance']:.2f} m"
        if seeks:
            ok &= s["final_distance_to_source"] < 1.0
            text += f", centroid {s['final_distance_to_source']:.2f} m from the source"
        else:
            ok &= s["formation_rms_error"] < 0.1
            text += f", formation RMS error {s['formation_rms_error']:.3f} m"
        return Outcome(text, bool(ok))

    return check


def quadrotors_reach_source(limit_m: float, formation_m: float) -> Callable[[dict], Outcome]:
    """Ch. 5: source found, formation kept, and the travel speed is the one k_T sets (k_T x K_FT's ramp gain)."""

    def check(s: dict) -> Outcome:
        d, f, v, v_set = s["final_distance_to_source"], s["formation_rms_error"], s["travel_speed"], s["set_speed"]
        return Outcome(
            f"centroid {d:.2f} m from the source, formation RMS error {f:.2f} m; travel speed {v:.2f} m/s "
            f"(k_T x ramp gain of K_FT = {v_set:.2f} m/s); largest tilt {s['max_tilt_deg']:.0f} deg (start-up transient)",
            d < limit_m and f < formation_m and abs(v / v_set - 1) < SPEED_TOLERANCE_QUADROTOR,
        )

    return check


def level(bound: float, speed: float | None = None) -> Callable[[dict], Outcome]:
    """Level error bounds after convergence; with ``speed``, the centroid's travel speed within 15 % of it."""

    def check(s: dict) -> Outcome:
        mean, mx, v = s["level_error_mean"], s["level_error_max"], s["travel_speed"]
        text = f"level error at the centroid mean {mean:.3f}, max {mx:.3f}; centroid speed {v:.2f} m/s"
        recovered = True
        if "recovery_s" in s:  # disturbance steps: back on the curve, and how fast
            recovered = bool(math.isfinite(s["recovery_s"]))
            text += f"; formation and level back {s['recovery_s']:.1f} s after the disturbance"
        fast = speed is None or abs(v / speed - 1) < LEVEL_SPEED_TOLERANCE
        return Outcome(text, mean < bound and mx < 2 * bound and fast and recovered)

    return check


def estimators_compared(estimators: tuple[str, ...], scales: tuple[float, ...]) -> Check:
    """Thesis Secs. 2.3/2.4: weighted <= unweighted < average at every scale; errors grow with the formation's size.

    Runs are labelled "<estimator> x<scale>"; the scales with every estimator measured are judged.
    """

    def check(runs: dict[str, dict]) -> Outcome:
        measured = [x for x in scales if all(f"{m} x{x:g}" in runs for m in estimators)]
        if not measured:
            return no_run("any estimator comparison")
        ok, parts = True, []
        for x in measured:
            e = {m: runs[f"{m} x{x:g}"] for m in estimators}
            ok &= e["weighted"]["rms_all"] <= e["unweighted"]["rms_all"] < e["average"]["rms_all"]
            parts.append(
                f"x{x:g}: RMS error all agents "
                + " / ".join(f"{m} {e[m]['rms_all']:.4f}" for m in estimators)
                + ", agent 1 "
                + " / ".join(f"{e[m]['rms_agent_1']:.4f}" for m in estimators)
                + ", direction error "
                + " / ".join(f"{e[m]['direction_deg_all']:.1f}" for m in estimators)
                + " deg"
            )
        for m in estimators:
            errors = [runs[f"{m} x{x:g}"]["rms_all"] for x in measured]
            ok &= all(a < b for a, b in zip(errors, errors[1:], strict=False))
        peak = runs[f"{estimators[0]} x{measured[0]:g}"]["peak_gradient"]
        return Outcome("; ".join(parts) + f" (peak true gradient {peak:.2f})", bool(ok))

    return check


def filters_compared(filters: tuple[str, ...], signals: tuple[str, ...], transient_s: float) -> Check:
    """Thesis Sec. 3.3: for beta >= 1 the modified filters track with a smaller error and converge faster.

    Runs are labelled "<filter> <signal>"; the first filter is the reference (Olfati-Saber & Shamma's).
    """
    reference, modified = filters[0], filters[1:]

    def check(runs: dict[str, dict]) -> Outcome:
        measured = [sig for sig in signals if all(f"{f} {sig}" in runs for f in filters)]
        if not measured:
            return no_run("any filter comparison")
        ok, parts = True, []
        for sig in measured:
            r = {f: runs[f"{f} {sig}"] for f in filters}
            ref = r[reference]
            ok &= all(r[f]["rms_after_transient"] < ref["rms_after_transient"] for f in modified)
            ok &= all(r[f]["convergence_s"] <= ref["convergence_s"] for f in modified)
            parts.append(
                f"{sig}: RMS error after {transient_s:g} s "
                + " / ".join(f"{f} {r[f]['rms_after_transient']:.3f}" for f in filters)
                + ", converged after "
                + " / ".join(f"{r[f]['convergence_s']:.2f}" for f in filters)
                + " s"
            )
        return Outcome("; ".join(parts), bool(ok))

    return check
