"""Checks across the sections of a mission and of a scenario (each section checks itself as it is read).

``check_mission`` is what an agent needs to hold: the graph meets thesis
Assumption 1, the model can fly the mode and the gains, and the sampled loop
is stable (core.sampled_data). ``check_world`` adds the run's size, the start
positions and the times of the world.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from swarm_agent.core import gain_design, graph, sampled_data, swarm_command
from swarm_agent.core.errors import ScenarioError
from swarm_agent.core.models import REGISTRY
from swarm_agent.core.scenario.schema import FIELD_DIMENSION, MAX_AGENT_STEPS, MAX_STEPS, Mission, Scenario

LABELS = ("name", "description", "source")  # what two equal missions may differ in


def check_mission(m: Mission) -> None:
    """Graph, model, mode and stability of a mission."""
    offsets = np.array(m.offsets)
    if m.estimator.method == "average":
        problems = [p for p in graph.assumption_1_violations(m.adjacency(), offsets[:, :1]) if "collinear" not in p]
    else:
        problems = graph.assumption_1_violations(m.adjacency(), offsets[:, :FIELD_DIMENSION])
    if problems and m.own_search is None:  # an agent's own search (infotaxis, surge_cast) estimates no gradient
        raise ScenarioError(
            "graph: thesis Assumption 1 does not hold: "
            + "; ".join(problems)
            + ". Add edges so every agent has at least 2 non-collinear neighbours in the formation."
        )
    c = m.controller
    if c.detection_radius <= c.avoidance_radius:
        raise ScenarioError(
            f"controller.detection_radius: {c.detection_radius} must exceed controller.avoidance_radius ({c.avoidance_radius})"
        )
    model_problem = m.model.check(c)
    if model_problem:
        raise ScenarioError(model_problem)
    if m.mode.kind not in m.model.mode_kinds:
        able = sorted(model.name for model in REGISTRY.values() if m.mode.kind in model.mode_kinds)
        raise ScenarioError(
            f"mode.kind: {m.mode.kind!r} is not available for {m.model.name} agents (they fly "
            f"{', '.join(m.model.mode_kinds)}); {m.mode.kind} needs {' or '.join(able)} agents"
        )
    if not m.model.avoids_collisions and (m.obstacles or c.k_o or (c.k_a and m.own_search is None)):
        able = sorted(model.name for model in REGISTRY.values() if model.avoids_collisions)
        raise ScenarioError(
            f"obstacles / controller.k_a / controller.k_o: avoidance is implemented for {' and '.join(able)} agents only, "
            f"not {m.model.name} (an own search, infotaxis or surge_cast, keeps any agents apart with controller.k_a)"
        )
    if any(p.law == "level_curve" for p in m.mode.phases) and c.k_psi <= 0:
        raise ScenarioError("controller.k_psi: must be positive for level-curve tracking (eq. (7.2))")
    if m.command_timeout_s < m.control_period_s:
        raise ScenarioError(
            f"command_timeout_s: {m.command_timeout_s} s is shorter than control_period_s ({m.control_period_s} s): "
            "every command would be stale before the next one; use a few control periods"
        )
    _check_formation_scale(m)
    if m.own_search is not None:  # each agent flies its own search: no formation or trajectory mode to check
        return
    gain_design.check_damping(m)  # a stated vehicle's loops first: the message proposes gains
    sampled_data.check_stability(m)


def _check_formation_scale(m: Mission) -> None:
    """The adaptive scale seeks sources (a stall means a maximum) and its agreement step must be stable."""
    fs = m.formation_scale
    if m.free_spacing is not None and m.mode.kind != "source_seeking":
        raise ScenarioError(
            f"formation.shape: a free formation seeks sources (the level-curve laws need a shape to keep); "
            f"this mission is {m.mode.kind}: use formation.shape fixed"
        )
    if m.plume_search is not None and (m.mode.kind != "source_seeking" or fs.enabled):
        raise ScenarioError(
            "plume_search: the plume search steers a source-seeking formation in place of the gradient "
            f"(this mission is {m.mode.kind}{', with formation_scale' if fs.enabled else ''}); "
            "use mode.kind source_seeking without formation_scale, or remove plume_search"
        )
    steering = (("formation_scale", fs.enabled), ("plume_search", m.plume_search is not None), (m.own_search, True))
    hopping_with = [name for name, on in steering if on and name is not None]  # what else would steer the formation
    if m.basin_hopping is not None and (m.mode.kind != "source_seeking" or hopping_with):
        raise ScenarioError(
            "basin_hopping: the legs steer a source-seeking formation in place of its gradient (this mission has "
            f"mode.kind {m.mode.kind}{''.join(', ' + n for n in hopping_with)}); use mode.kind "
            "source_seeking without formation_scale, plume_search, infotaxis and surge_cast, or remove basin_hopping"
        )
    search = m.own_search
    if m.infotaxis is not None and m.surge_cast is not None:
        raise ScenarioError("infotaxis, surge_cast: each agent flies one search of its own; keep one of the two")
    if search is not None and (m.mode.kind != "source_seeking" or fs.enabled or m.plume_search is not None):
        raise ScenarioError(
            f"{search}: each agent flies its own search, in place of the formation's laws (this mission has "
            f"mode.kind {m.mode.kind}{', formation_scale' if fs.enabled else ''}"
            f"{', plume_search' if m.plume_search is not None else ''}); use mode.kind source_seeking without "
            f"formation_scale and plume_search, or remove {search}"
        )
    if search is not None and not m.model.flies_velocity_searches:
        able = sorted(model.name for model in REGISTRY.values() if model.flies_velocity_searches)
        raise ScenarioError(f"{search}: its velocity loop flies {' or '.join(able)} agents; agents.model is {m.model.name}")
    if not fs.enabled:
        return
    if m.free_spacing is not None:
        raise ScenarioError(
            "formation_scale: a free formation has no offsets to scale; remove formation_scale or use shape fixed"
        )
    if m.mode.kind != "source_seeking":
        raise ScenarioError(
            f"formation_scale: the adaptive scale takes a stall for a maximum, so it needs mode.kind source_seeking "
            f"(this mission is {m.mode.kind}); remove formation_scale or set enabled: false"
        )
    lam = float(np.linalg.eigvalsh(graph.laplacian(m.adjacency()))[-1])
    limit = 2.0 / (lam * m.control_period_s)
    if fs.agreement_gain >= limit:
        raise ScenarioError(
            f"formation_scale.agreement_gain: {fs.agreement_gain} 1/s makes the scale's agreement step unstable at "
            f"control_period_s = {m.control_period_s} s on this graph (largest Laplacian eigenvalue {lam:.3g}); "
            f"use less than {limit:.3g}"
        )


def check_world(s: Scenario) -> None:
    """Run size, start positions and times of a scenario whose mission has passed ``check_mission``."""
    m, w = s.mission, s.world
    steps = w.duration_s / m.control_period_s
    if not steps <= MAX_STEPS or steps * s.n_agents > MAX_AGENT_STEPS:
        raise ScenarioError(
            f"duration_s / control_period_s: {steps:.3g} steps of {s.n_agents} agents; a run has at most {MAX_STEPS} steps "
            f"and {MAX_AGENT_STEPS:.3g} agent-steps (this bounds memory and the bag): shorten duration_s or lengthen "
            "control_period_s"
        )
    start = np.array(w.initial_positions)
    dist = np.linalg.norm(start[:, None] - start[None, :], axis=-1) + np.diag(np.full(s.n_agents, np.inf))
    i, j = np.unravel_index(np.argmin(dist), dist.shape)
    if dist[i, j] == 0.0:
        raise ScenarioError(
            f"agents.initial_positions: agents {i + 1} and {j + 1} both start at {list(start[i])}; "
            "two agents cannot share a point (move one of them)"
        )
    c = m.controller
    if m.senses_nearby_agents and c.k_a > 0 and dist[i, j] <= c.avoidance_radius:  # unicycles, own searches
        raise ScenarioError(
            f"agents.initial_positions: agents {i + 1} and {j + 1} start {dist[i, j]:.3g} m apart, inside the "
            f"avoidance radius controller.avoidance_radius = {c.avoidance_radius} m"
        )
    if 1.0 + w.field.spread_rate * w.duration_s <= 0.1:
        raise ScenarioError(
            f"field.spread_rate: {w.field.spread_rate} shrinks the field to nothing within duration_s = {w.duration_s}; "
            f"use a rate above {-0.9 / w.duration_s:.3g}"
        )
    if m.steers_by_wind and not w.sensors.has_anemometer:
        search = "plume_search" if m.plume_search is not None else m.own_search
        raise ScenarioError(f"{search}: the agents steer by the wind; give them anemometers (sensors.anemometer)")
    for k, d in enumerate(w.disturbances):
        if d.time_s > w.duration_s:
            raise ScenarioError(f"disturbances[{k}].time_s: {d.time_s} is after the end of the run (duration_s = {w.duration_s})")
    for k, command in enumerate(w.commands):
        if command.switch_s > w.duration_s:
            raise ScenarioError(
                f"commands[{k}].time_s: {command.switch_s} is after the end of the run (duration_s = {w.duration_s})"
            )
        if (reason := swarm_command.problem(command, m)) is not None:
            raise ScenarioError(f"commands[{k}]: {reason}")
    if abs(s.steps * m.control_period_s - w.duration_s) > 1e-9 * w.duration_s:
        raise ScenarioError(f"duration_s: {w.duration_s} is not a whole number of control periods ({m.control_period_s} s)")


def check_run_mode(m: Mission, realtime: bool) -> None:
    """What a mission needs of the run's mode: plain Twist commands carry no stamp, so they need real time."""
    if m.robots.unstamped_commands and not realtime:
        raise ScenarioError(
            "robots.unstamped_commands: lockstep pairs each command with its step by the stamp; plain Twist has "
            "none, so run in real time (--realtime) or remove it"
        )


def mission_differences(a: Mission, b: Mission) -> list[str]:
    """The fields in which two missions differ, their labels (name, description, file) aside."""
    return [f.name for f in dataclasses.fields(Mission) if f.name not in LABELS and getattr(a, f.name) != getattr(b, f.name)]
