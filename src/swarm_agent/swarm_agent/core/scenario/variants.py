"""Variants of a scenario: its YAML data with dotted-key changes, for reproductions and sweeps."""

from __future__ import annotations

import copy

import numpy as np

from swarm_agent.core.errors import ScenarioError


def apply_changes(data: dict, changes: dict) -> dict:
    """A scenario's YAML data with ``changes`` applied (for variants and sweeps); validate with scenario_from_dict.

    Keys are dotted paths (``estimator.method``, ``filters.beta_concentration``);
    the key ``scale`` multiplies the formation offsets and the start
    positions' spread about agent 1 (the formation's size).
    """
    data = copy.deepcopy(data)
    for key, value in changes.items():
        if key == "scale":
            start = np.array(data["agents"]["initial_positions"], dtype=float)
            data["agents"]["initial_positions"] = (start[0] + value * (start - start[0])).tolist()
            data["formation"]["offsets"] = (value * np.array(data["formation"]["offsets"], dtype=float)).tolist()
            continue
        *path, last = key.split(".")
        node = data
        for part in path:
            child = node.setdefault(part, {})
            if not isinstance(child, dict):
                raise ScenarioError(f"{key}: {part} is not a section of the scenario")
            node = child
        node[last] = value
    return data
