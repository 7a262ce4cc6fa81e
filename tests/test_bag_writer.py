"""The bag writer alone: a bag that rosbag2 Jazzy (as check_mcap.py sees it) opens."""

from __future__ import annotations

from pathlib import Path

import yaml
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from swarm_runtime.bag_writer import BagWriter, QosDescription

from conftest import check_bag


def test_a_written_bag_has_version_9_metadata_with_qos_as_lists_and_passes_the_checker(tmp_path: Path) -> None:
    bag = BagWriter(tmp_path / "run.mcap")
    bag.add_topic("/clock", "rosgraph_msgs/msg/Clock", [QosDescription(history="keep_last", depth=10)])
    for k in range(5):
        msg = Clock()
        msg.clock.sec = k
        bag.write("/clock", serialize_message(msg), 1_000_000_000 + k, 1_000_000_000 + k)
    bag.close()
    info = yaml.safe_load((tmp_path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["version"] == 9 and info["message_count"] == 5
    (topic,) = info["topics_with_message_count"]
    qos = topic["topic_metadata"]["offered_qos_profiles"]
    assert isinstance(qos, list) and qos[0]["depth"] == 10 and qos[0]["history"] == "keep_last"
    report = check_bag(tmp_path / "run.mcap")
    assert "/clock" in report and "RESULT: PASS" in report
