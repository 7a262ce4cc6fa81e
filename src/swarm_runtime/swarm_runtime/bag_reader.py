"""Reading swarm-seek bags back: messages, the run's scenario, trajectories.

A finished bag (MCAP magic at both ends) is read through its index, in
log-time order. An unfinished one (the recorder was killed, the disk filled)
is streamed from the start up to its last complete record, in the order it
was written, and ``bag_status`` says so; ``scripts/repair_bag.sh`` rewrites
it as a finished bag. Anything else is a BagError with one line saying why.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from mcap.reader import make_reader
from mcap.records import Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from rclpy.serialization import deserialize_message

from field_server.trajectories import Trajectories, tilts
from swarm_agent import conversions, model_messages, topics
from swarm_agent.cdr_codec import Codec, DecodeError
from swarm_agent.conversions import Fields
from swarm_agent.core.errors import ScenarioError
from swarm_agent.core.scenario import Mission, Scenario, scenario_from_dict
from swarm_agent.core.scenario.yaml_file import parse_yaml

SCENARIO_METADATA = "swarm_seek"  # MCAP metadata record holding the run's scenario
MCAP_MAGIC = b"\x89MCAP0\r\n"
COMPLETE, UNFINISHED = "complete", "unfinished"


class BagError(ValueError):
    """The file is not a readable swarm-seek bag; the message names it and says why."""


def message_class(type_name: str) -> type:
    """The Python class of 'pkg/msg/Type'."""
    pkg, sub, name = type_name.split("/")
    return getattr(importlib.import_module(f"{pkg}.{sub}"), name)


def bag_file(given: str | Path) -> Path:
    """The .mcap file a user means: the path itself, or run.mcap inside a run directory."""
    path = Path(given)
    return path / "run.mcap" if path.is_dir() else path


def bag_status(path: Path) -> str:
    """COMPLETE (magic at both ends) or UNFINISHED (magic at the start only); BagError otherwise."""
    try:
        with open(path, "rb") as f:
            head = f.read(len(MCAP_MAGIC))
            f.seek(0, 2)
            size = f.tell()
            f.seek(max(0, size - len(MCAP_MAGIC)))
            tail = f.read()
    except IsADirectoryError:
        raise BagError(f"{path}: a directory without run.mcap") from None
    except OSError as exc:
        raise BagError(f"{path}: cannot read it ({exc.strerror})") from None
    if size == 0:
        raise BagError(f"{path}: the file is empty")
    if head != MCAP_MAGIC:
        raise BagError(f"{path}: not an MCAP file (no MCAP magic at its start)")
    return COMPLETE if size > 2 * len(MCAP_MAGIC) and tail == MCAP_MAGIC else UNFINISHED


def stream_records(path: Path) -> Iterator[Any]:
    """Every record of an unfinished bag, streamed, up to the first one that is cut off or corrupt."""
    with open(path, "rb") as f:
        records = StreamReader(f, emit_chunks=False).records
        while True:
            try:
                record = next(records)
            except StopIteration:
                return
            except Exception:  # the cut-off tail of an unfinished bag, whatever the library raises
                return
            yield record


def _raw_messages(path: Path, wanted: set[str] | None) -> Iterator[tuple[str, str, int, bytes]]:
    """(topic, type name, log_time_ns, CDR bytes) of a bag, finished or not."""
    if bag_status(path) == COMPLETE:
        try:
            with open(path, "rb") as f:
                reader = make_reader(f)
                for schema, channel, message in reader.iter_messages(
                    topics=sorted(wanted) if wanted else None, log_time_order=True
                ):
                    if schema is not None:
                        yield channel.topic, schema.name, message.log_time, message.data
        except Exception as exc:  # mcap raises many kinds for a damaged file
            raise BagError(f"{path}: a damaged MCAP file ({type(exc).__name__}: {exc})") from None
        return
    schemas: dict[int, str] = {}
    channels: dict[int, tuple[str, int]] = {}
    for record in stream_records(path):
        if isinstance(record, Schema):
            schemas[record.id] = record.name
        elif isinstance(record, Channel):
            channels[record.id] = (record.topic, record.schema_id)
        elif isinstance(record, Message) and record.channel_id in channels:
            topic, schema_id = channels[record.channel_id]
            if schema_id in schemas and (not wanted or topic in wanted):
                yield topic, schemas[schema_id], record.log_time, record.data


def read_raw(path: Path, wanted: set[str] | None = None) -> Iterator[tuple[str, str, int, bytes]]:
    """(topic, type name, log_time_ns, CDR bytes): log-time order (a finished bag) or written order (unfinished)."""
    return _raw_messages(path, wanted)


def read_messages(path: Path, wanted: set[str] | None = None) -> Iterator[tuple[str, int, Any]]:
    """(topic, log_time_ns, message), optionally only ``wanted`` topics; a CDR payload that does not decode is a BagError."""
    classes: dict[str, type] = {}
    for topic, type_name, log_time, data in _raw_messages(path, wanted):
        try:
            cls = classes.get(type_name) or classes.setdefault(type_name, message_class(type_name))
            yield topic, log_time, deserialize_message(data, cls)
        except Exception as exc:  # rclpy raises several kinds for a bad payload or type
            raise BagError(f"{path}: a {type_name} message on {topic} does not decode ({exc})") from None


def read_fields(path: Path, wanted: set[str], fields: Codec) -> Iterator[tuple[str, int, Fields]]:
    """(topic, log_time_ns, the message's fields) of ``wanted`` topics of one type, decoded by its raw CDR codec
    (swarm_agent.cdr_codec: several times faster than message objects); a payload that does not decode is a
    BagError."""
    for topic, type_name, log_time, data in _raw_messages(path, wanted):
        if type_name.rsplit("/", 1)[-1] != fields.msg_type.__name__:
            raise BagError(f"{path}: {topic} records {type_name}, not {fields.msg_type.__name__}")
        try:
            yield topic, log_time, fields.decode(data)
        except DecodeError as exc:
            raise BagError(f"{path}: a {type_name} message on {topic} does not decode ({exc})") from None


def _metadata_records(path: Path) -> Iterator[tuple[str, dict[str, str]]]:
    if bag_status(path) == COMPLETE:
        try:
            with open(path, "rb") as f:
                for record in make_reader(f).iter_metadata():
                    yield record.name, dict(record.metadata)
        except Exception as exc:  # mcap raises many kinds for a damaged file
            raise BagError(f"{path}: a damaged MCAP file ({type(exc).__name__}: {exc})") from None
        return
    for record in stream_records(path):
        if isinstance(record, Metadata):
            yield record.name, dict(record.metadata)


def run_metadata(path: Path) -> dict[str, str]:
    """The recorder's metadata record of a run: scenario_file, scenario_yaml and, if any were injected, faults."""
    for name, metadata in _metadata_records(path):
        if name == SCENARIO_METADATA:
            return metadata
    raise BagError(f"{path}: no '{SCENARIO_METADATA}' metadata record: not a swarm-seek run bag")


def scenario_text(path: Path) -> tuple[str, str]:
    """(file name, YAML text) of the scenario the run was started with (stored by the recorder)."""
    metadata = run_metadata(path)
    if not {"scenario_file", "scenario_yaml"} <= set(metadata):
        raise BagError(f"{path}: its '{SCENARIO_METADATA}' metadata record lacks the scenario")
    return metadata["scenario_file"], metadata["scenario_yaml"]


def bag_topics(path: Path) -> set[str]:
    """The topics that have messages in the bag (a finished bag's summary says; an unfinished one is streamed)."""
    if bag_status(path) == UNFINISHED:
        return {topic for topic, _, _, _ in _raw_messages(path, None)}
    try:
        with open(path, "rb") as f:
            summary = make_reader(f).get_summary()
    except Exception as exc:  # mcap raises many kinds for a damaged file
        raise BagError(f"{path}: a damaged MCAP file ({type(exc).__name__}: {exc})") from None
    if summary is None or summary.statistics is None:
        raise BagError(f"{path}: a finished MCAP file without a summary; scripts/repair_bag.sh rewrites it")
    counts = summary.statistics.channel_message_counts
    return {c.topic for cid, c in summary.channels.items() if counts.get(cid, 0) > 0}


def bag_scenario(path: Path) -> Scenario:
    """The scenario of the run, validated as on load and checked against the bag's topics."""
    name, text = scenario_text(path)
    try:
        scenario = scenario_from_dict(parse_yaml(text), name)
    except ScenarioError as exc:
        raise BagError(f"{path}: the scenario stored in the bag is not valid: {exc}") from None
    recorded = {t for t in bag_topics(path) if t.endswith("/" + topics.GROUND_TRUTH_ODOM)}
    expected = {topics.topic(scenario.mission, i, topics.GROUND_TRUTH_ODOM) for i in range(1, scenario.n_agents + 1)}
    if recorded != expected:
        raise BagError(
            f"{path}: the stored scenario has {scenario.n_agents} agents but the bag records the ground truth of "
            f"{len(recorded)}: they do not belong together"
        )
    return scenario


def ground_truth(path: Path, mission: Mission) -> Trajectories:
    """True states from the ground_truth/odom topics, one row per simulated step."""
    n_agents, model = mission.n_agents, mission.model
    wanted = {topics.topic(mission, i, topics.GROUND_TRUTH_ODOM): i - 1 for i in range(1, n_agents + 1)}
    messages = model_messages.for_model(model)
    rows: dict[int, dict[int, tuple]] = {}
    for topic, _, msg in read_fields(path, set(wanted), conversions.ODOMETRY):
        stamp = conversions.header_ns(msg)
        r = messages.odometry_reading(msg)
        tilted = float(tilts(r.attitude)) if r.attitude is not None else 0.0
        rows.setdefault(stamp, {})[wanted[topic]] = (r.position, r.velocity, r.heading, tilted)
    stamps = sorted(s for s, r in rows.items() if len(r) == n_agents)
    dim = model.position_dimension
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
    concentration_state: np.ndarray  # (K, N) phi_i[k], the filter states
    gradient: np.ndarray  # (K, N, 2) the estimate of step k - 1 (ConsensusState.gradient)
    formation_scale: np.ndarray  # (K, N) s_i[k], the adaptive formation scale (docs/beyond.md)


def consensus_series(path: Path, mission: Mission) -> ConsensusSeries:
    n_agents = mission.n_agents
    wanted = {topics.topic(mission, i, topics.CONSENSUS): i - 1 for i in range(1, n_agents + 1)}
    rows: dict[int, dict[int, Any]] = {}
    for topic, _, msg in read_messages(path, set(wanted)):
        rows.setdefault(msg.step, {})[wanted[topic]] = msg
    steps = sorted(k for k, r in rows.items() if len(r) == n_agents)
    table = [[rows[k][i] for i in range(n_agents)] for k in steps]
    return ConsensusSeries(
        np.array(steps, dtype=int),
        np.array([[m.concentration_state for m in row] for row in table]).reshape(-1, n_agents),
        np.array([[[m.gradient.x, m.gradient.y] for m in row] for row in table]).reshape(-1, n_agents, 2),
        np.array([[m.formation_scale for m in row] for row in table]).reshape(-1, n_agents),
    )
