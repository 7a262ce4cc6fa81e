"""Writing bags the way rosbag2's MCAP storage (Jazzy) does, without rosbag2.

Profile ``ros2``; one schema per type (``ros2msg`` text with dependencies);
channels with ``cdr`` encoding and ``offered_qos_profiles`` /
``topic_type_hash`` metadata; log and publish times as the caller gives
them (recorder_node says which clock); zstd chunks with message indexes; at close a ``rosbag2`` metadata
record (BagMetadata version 9) and a ``metadata.yaml`` beside the file, so the
directory is also a bag directory for ``ros2 bag play``. The MCAP channel
metadata holds ``offered_qos_profiles`` as a string of YAML; BagMetadata
version 9 holds it as a YAML list (rosbag2_storage's decoder reads a list for
version >= 9 and a string for 4-8, and refuses the other form). The file is flushed
after every message (a no-op until a chunk is complete): a writer killed
hard loses only the chunk it was filling.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import yaml
from mcap.writer import CompressionType, Writer

from swarm_runtime.ros2msg import schema_text, type_hash

BAG_VERSION = 9
ROS_DISTRO = "jazzy"
CHUNK_SIZE = 256 * 1024  # [bytes]; about a second of a 7-agent lockstep run
INFINITE = {"sec": 2147483647, "nsec": 4294967295}  # rosbag2's spelling of an infinite duration


@dataclass(frozen=True)
class QosDescription:
    """One offered QoS profile, with rosbag2's version-9 enum names."""

    history: str = "unknown"
    depth: int = 0
    reliability: str = "reliable"
    durability: str = "volatile"
    liveliness: str = "automatic"

    def as_dict(self) -> dict:
        return {
            "history": self.history,
            "depth": self.depth,
            "reliability": self.reliability,
            "durability": self.durability,
            "deadline": dict(INFINITE),
            "lifespan": dict(INFINITE),
            "liveliness": self.liveliness,
            "liveliness_lease_duration": dict(INFINITE),
            "avoid_ros_namespace_conventions": False,
        }


def qos_yaml(profiles: list[QosDescription]) -> str:
    """The channel-metadata form: the profile list serialised as one YAML string."""
    return yaml.safe_dump([p.as_dict() for p in profiles], sort_keys=False)


class BagWriter:
    """An MCAP bag being written; ``close()`` finalises it (summary, metadata)."""

    def __init__(self, path: Path):
        self.path = Path(path)
        self._file = open(self.path, "wb")  # noqa: SIM115 - closed in close()
        self._writer = Writer(self._file, chunk_size=CHUNK_SIZE, compression=CompressionType.ZSTD)
        self._writer.start(profile="ros2", library="swarm-seek recorder (mcap-python)")
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self._topics: dict[str, dict] = {}  # topic -> metadata for BagMetadata
        self._counts: dict[str, int] = {}
        self._first: int | None = None
        self._last: int | None = None
        self.closed = False

    def add_topic(self, topic: str, type_name: str, qos: list[QosDescription]) -> None:
        """Register a topic of type 'pkg/msg/Type' before its first message."""
        if type_name not in self._schemas:
            self._schemas[type_name] = self._writer.register_schema(type_name, "ros2msg", schema_text(type_name).encode())
        metadata = {"offered_qos_profiles": qos_yaml(qos), "topic_type_hash": type_hash(type_name)}
        self._channels[topic] = self._writer.register_channel(topic, "cdr", self._schemas[type_name], metadata)
        self._topics[topic] = {
            "name": topic,
            "type": type_name,
            "serialization_format": "cdr",
            "offered_qos_profiles": [p.as_dict() for p in qos],  # version 9: a YAML list node
            "type_description_hash": metadata["topic_type_hash"],
        }
        self._counts[topic] = 0

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        """An MCAP metadata record (rosbag2 ignores names other than 'rosbag2')."""
        self._writer.add_metadata(name, data)
        self._file.flush()

    @property
    def message_count(self) -> int:
        return sum(self._counts.values())

    def topic_count(self, topic: str) -> int:
        """Messages written on ``topic`` so far (0 before its first)."""
        return self._counts.get(topic, 0)

    def has_topic(self, topic: str) -> bool:
        return topic in self._channels

    def write(self, topic: str, data: bytes, log_time_ns: int, publish_time_ns: int) -> None:
        self._writer.add_message(self._channels[topic], log_time_ns, data, publish_time_ns, self._counts[topic])
        self._counts[topic] += 1
        self._file.flush()
        self._first = log_time_ns if self._first is None else min(self._first, log_time_ns)
        self._last = log_time_ns if self._last is None else max(self._last, log_time_ns)

    def bag_metadata(self) -> dict:
        start = self._first or 0
        duration = (self._last or start) - start
        total = sum(self._counts.values())
        return {
            "version": BAG_VERSION,
            "storage_identifier": "mcap",
            "duration": {"nanoseconds": duration},
            "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": total,
            "topics_with_message_count": [
                {"topic_metadata": self._topics[t], "message_count": self._counts[t]} for t in sorted(self._topics)
            ],
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [self.path.name],
            "files": [
                {
                    "path": self.path.name,
                    "starting_time": {"nanoseconds_since_epoch": start},
                    "duration": {"nanoseconds": duration},
                    "message_count": total,
                }
            ],
            "custom_data": {},
            "ros_distro": ROS_DISTRO,
        }

    def close(self) -> None:
        """Finalise: the rosbag2 metadata record, the summary, then metadata.yaml."""
        if self.closed:
            return
        self.closed = True
        metadata = self.bag_metadata()
        try:
            self._writer.add_metadata("rosbag2", {"serialized_metadata": yaml.safe_dump(metadata, sort_keys=False)})
            self._writer.finish()
            self._file.flush()
        except OSError:
            try:  # release the file; what reached the disk stays (an unfinished bag)
                self._file.close()
            except OSError:
                pass
            raise
        self._file.close()
        info = yaml.safe_dump({"rosbag2_bagfile_information": metadata}, sort_keys=False)
        (self.path.parent / "metadata.yaml").write_text(info)
