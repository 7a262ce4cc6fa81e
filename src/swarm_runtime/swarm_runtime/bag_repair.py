"""Repairing an unfinished bag: ``scripts/repair_bag.sh BAG``.

A bag whose recorder was killed or ran out of disk has no summary and no
closing magic; players that seek (``ros2 bag``, Foxglove) refuse it. This
streams what it holds up to its last complete record and writes it again as
a finished bag (summary, ``rosbag2`` metadata record, ``metadata.yaml``)
under the same name; the original is kept beside it as ``BAG.unfinished``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import yaml
from mcap.records import Channel, Message, Metadata, Schema

from swarm_agent import exit_codes
from swarm_runtime.bag_reader import COMPLETE, BagError, bag_file, bag_status, stream_records
from swarm_runtime.bag_writer import BagWriter, QosDescription


def qos_from_metadata(text: str) -> list[QosDescription]:
    """The offered QoS profiles of a channel's metadata string (the fields BagWriter keeps)."""
    try:
        profiles = yaml.safe_load(text) or []
    except yaml.YAMLError:
        return [QosDescription()]
    fields = ("history", "depth", "reliability", "durability", "liveliness")
    return [QosDescription(**{k: p[k] for k in fields if k in p}) for p in profiles if isinstance(p, dict)] or [QosDescription()]


def repair(bag: Path) -> tuple[Path, int]:
    """Rewrite an unfinished ``bag`` as a finished one; returns (the kept original, messages written)."""
    if bag_status(bag) == COMPLETE:
        raise BagError(f"{bag}: the bag is finished already; nothing to repair")
    original = bag.with_name(bag.name + ".unfinished")
    if original.exists():
        raise BagError(f"{original} exists: move it away first (an earlier repair kept it)")
    bag.rename(original)
    writer = BagWriter(bag)
    try:
        schemas: dict[int, str] = {}
        channels: dict[int, str] = {}
        for record in stream_records(original):
            if isinstance(record, Schema):
                schemas[record.id] = record.name
            elif isinstance(record, Channel) and record.schema_id in schemas:
                qos = qos_from_metadata(record.metadata.get("offered_qos_profiles", ""))
                writer.add_topic(record.topic, schemas[record.schema_id], qos)
                channels[record.id] = record.topic
            elif isinstance(record, Metadata) and record.name != "rosbag2":
                writer.add_metadata(record.name, dict(record.metadata))
            elif isinstance(record, Message) and record.channel_id in channels:
                writer.write(channels[record.channel_id], record.data, record.log_time, record.publish_time)
        writer.close()
    except BaseException:
        writer.close()
        bag.unlink(missing_ok=True)
        original.rename(bag)
        raise
    return original, writer.message_count


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="repair_bag.sh", description=__doc__.splitlines()[0])
    parser.add_argument("bag", help="run.mcap (or its directory)")
    opts = parser.parse_args(argv)
    bag = bag_file(opts.bag)
    try:
        original, count = repair(bag)
    except (BagError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return exit_codes.BAD_INPUT
    print(f"wrote {bag} ({count} messages, finished); the unfinished original is {original}")
    return exit_codes.OK


if __name__ == "__main__":
    sys.exit(main())
