"""Reading swarm-seek bags back: messages, the run's scenario, trajectories."""

from __future__ import annotations

import dataclasses
import importlib
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from mcap.reader import make_reader
from rclpy.serialization import deserialize_message

from swarm_agent import conversions, topics
from swarm_agent.core.scenario import Scenario, position_dimension, scenario_from_dict
from swarm_agent.core.scenario_file import parse_yaml

SCENARIO_METADATA = "swarm_seek"  # MCAP metadata record holding the run's scenario


def message_class(type_name: str) -> type:
    """The Python class of 'pkg/msg/Type'."""
    pkg, sub, name = type_name.split("/")
    return getattr(importlib.import_module(f"{pkg}.{sub}"), name)


def read_messages(path: Path, wanted: set[str] | None = None) -> Iterator[tuple[str, int, Any]]:
    """(topic, log_time_ns, message) in log-time order, optionally only ``wanted`` topics."""
    classes: dict[str, type] = {}
    with open(path, "rb") as f:
        reader = make_reader(f)
        for schema, channel, message in reader.iter_messages(topics=sorted(wanted) if wanted else None, log_time_order=True):
            if schema is None:
                continue
            cls = classes.get(schema.name) or classes.setdefault(schema.name, message_class(schema.name))
            yield channel.topic, message.log_time, deserialize_message(message.data, cls)


def read_raw(path: Path) -> Iterator[tuple[str, str, int, bytes]]:
    """(topic, type name, log_time_ns, CDR bytes) in log-time order."""
    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages(log_time_order=True):
            if schema is None:
                continue
            yield channel.topic, schema.name, message.log_time, message.data


def scenario_text(path: Path) -> tuple[str, str]:
    """(file name, YAML text) of the scenario the run was started with (stored by the recorder)."""
    with open(path, "rb") as f:
        for record in make_reader(f).iter_metadata():
            if record.name == SCENARIO_METADATA:
                return record.metadata["scenario_file"], record.metadata["scenario_yaml"]
    raise ValueError(f"{path}: no '{SCENARIO_METADATA}' metadata record: not a swarm-seek run bag")


def bag_scenario(path: Path) -> Scenario:
    """The scenario of the run, validated as on load."""
    name, text = scenario_text(path)
    return scenario_from_dict(parse_yaml(text), name)


@dataclass(frozen=True)
class Trajectories:
    time: np.ndarray  # (K+1,) time since the first step [s]
    positions: np.ndarray  # (K+1, N, p) true positions [m] (p = 3 for quadrotors)
    velocities: np.ndarray  # (K+1, N, p)
    headings: np.ndarray  # (K+1, N)
    tilts: np.ndarray  # (K+1, N) quadrotors: |(roll, pitch)| [rad]; zeros otherwise

    def save(self, path: Path) -> None:
        np.savez_compressed(path, **{f.name: getattr(self, f.name) for f in dataclasses.fields(self)})

    @classmethod
    def load(cls, path: Path) -> Trajectories:
        """What ``save`` wrote (run_swarm.sh writes trajectories.npz beside the bag)."""
        with np.load(path) as f:
            return cls(**{field.name: f[field.name] for field in dataclasses.fields(cls)})


def ground_truth(path: Path, n_agents: int, model: str) -> Trajectories:
    """True states from the ground_truth/odom topics, one row per simulated step."""
    wanted = {topics.topic(i, topics.GROUND_TRUTH_ODOM): i - 1 for i in range(1, n_agents + 1)}
    rows: dict[int, dict[int, tuple]] = {}
    for topic, _, msg in read_messages(path, set(wanted)):
        stamp = conversions.ns_from_stamp(msg.header.stamp)
        if model == "quadrotor":
            position, velocity, attitude = conversions.quadrotor_odometry_arrays(msg)
            reading = (position, velocity, float(attitude[4]), float(np.hypot(attitude[0], attitude[2])))
        else:
            reading = (*conversions.odometry_arrays(msg), 0.0)
        rows.setdefault(stamp, {})[wanted[topic]] = reading
    stamps = sorted(s for s, r in rows.items() if len(r) == n_agents)
    dim = position_dimension(model)
    pos = np.array([[rows[s][i][0] for i in range(n_agents)] for s in stamps]).reshape(-1, n_agents, dim)
    vel = np.array([[rows[s][i][1] for i in range(n_agents)] for s in stamps]).reshape(-1, n_agents, dim)
    head = np.array([[rows[s][i][2] for i in range(n_agents)] for s in stamps]).reshape(-1, n_agents)
    tilt = np.array([[rows[s][i][3] for i in range(n_agents)] for s in stamps]).reshape(-1, n_agents)
    t = (np.array(stamps) - stamps[0]) / 1e9 if stamps else np.zeros(0)  # real-time runs stamp with system time
    return Trajectories(t, pos, vel, head, tilt)


@dataclass(frozen=True)
class ConsensusSeries:
    """What the agents shared, from their consensus topics, one row per step (complete steps only)."""

    steps: np.ndarray  # (K,) the step numbers k
    concentration_input: np.ndarray  # (K, N) u_psi,i[k]
    concentration_state: np.ndarray  # (K, N) phi_i[k], the filter states
    gradient: np.ndarray  # (K, N, 2) the estimate of step k - 1 (ConsensusState.gradient)


def consensus_series(path: Path, n_agents: int) -> ConsensusSeries:
    wanted = {topics.topic(i, topics.CONSENSUS): i - 1 for i in range(1, n_agents + 1)}
    rows: dict[int, dict[int, Any]] = {}
    for topic, _, msg in read_messages(path, set(wanted)):
        rows.setdefault(msg.step, {})[wanted[topic]] = msg
    steps = sorted(k for k, r in rows.items() if len(r) == n_agents)
    table = [[rows[k][i] for i in range(n_agents)] for k in steps]
    return ConsensusSeries(
        np.array(steps, dtype=int),
        np.array([[m.concentration_input for m in row] for row in table]).reshape(-1, n_agents),
        np.array([[m.concentration_state for m in row] for row in table]).reshape(-1, n_agents),
        np.array([[[m.gradient.x, m.gradient.y] for m in row] for row in table]).reshape(-1, n_agents, 2),
    )
