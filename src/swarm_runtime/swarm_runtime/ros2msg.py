"""Message definitions as rosbag2 stores them: ``ros2msg`` schema text and RIHS01 hashes.

The text of a type is its .msg file followed, for every type it depends on
(sorted, each once), by a line of 80 '=', a line ``MSG: pkg/Type`` and that
type's .msg file, which is what rosbag2's MCAP storage writes. The RIHS01
type hash is read from the .json rosidl installs beside each .msg. And the
one field read from serialized bytes: a /clock message's time
(``clock_time_ns``), which the recorder and the live view need per step.
"""

from __future__ import annotations

import json
import os
import re
import struct
import sys
from functools import cache
from pathlib import Path

PRIMITIVES = frozenset("bool byte char float32 float64 int8 uint8 int16 uint16 int32 uint32 int64 uint64 string wstring".split())
DELIMITER = "=" * 80


def _split(type_name: str) -> tuple[str, str]:
    """'geometry_msgs/msg/Point' or 'geometry_msgs/Point' -> ('geometry_msgs', 'Point')."""
    parts = type_name.split("/")
    return parts[0], parts[-1]


def _prefixes() -> list[str]:
    """Install prefixes to search: AMENT_PREFIX_PATH (a ROS install), then this Python's prefix (the wheels)."""
    return [p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p] + [sys.prefix]


def _share_file(type_name: str, suffix: str) -> Path:
    pkg, name = _split(type_name)
    for prefix in _prefixes():
        path = Path(prefix) / "share" / pkg / "msg" / f"{name}{suffix}"
        if path.exists():
            return path
    raise FileNotFoundError(f"no installed definition of {type_name} ({name}{suffix}) under {_prefixes()}")


@cache
def msg_text(type_name: str) -> str:
    return _share_file(type_name, ".msg").read_text()


def _field_types(type_name: str) -> list[str]:
    pkg, _ = _split(type_name)
    found = []
    for line in msg_text(type_name).splitlines():
        line = line.split("#", 1)[0].strip()
        m = re.match(r"([A-Za-z0-9_/]+)(?:<=\d+)?(?:\[[^\]]*\])?\s+\w+", line)
        if not m or m.group(1) in PRIMITIVES:  # blank, comment, primitive (constants are primitive)
            continue
        base = m.group(1)
        if base == "Header":
            found.append("std_msgs/Header")
        else:
            found.append(base if "/" in base else f"{pkg}/{base}")
    return [f"{_split(t)[0]}/{_split(t)[1]}" for t in found]


def dependencies(type_name: str) -> list[str]:
    """Every message type ``type_name`` uses, directly or not, as sorted 'pkg/Type'."""
    seen: set[str] = set()
    stack = _field_types(type_name)
    while stack:
        t = stack.pop()
        if t not in seen:
            seen.add(t)
            stack.extend(_field_types(t))
    return sorted(seen)


@cache
def schema_text(type_name: str) -> str:
    """The ``ros2msg`` schema of ``type_name`` ('pkg/msg/Type') with all its dependencies."""
    parts = [msg_text(type_name)]
    for dep in dependencies(type_name):
        parts.append(f"\n{DELIMITER}\nMSG: {dep}\n{msg_text(dep)}")
    return "".join(parts)


@cache
def type_hash(type_name: str) -> str:
    """RIHS01 hash of ``type_name`` ('pkg/msg/Type') from its installed type description."""
    pkg, name = _split(type_name)
    full = f"{pkg}/msg/{name}"
    data = json.loads(_share_file(type_name, ".json").read_text())
    return next(h["hash_string"] for h in data["type_hashes"] if h["type_name"] == full)


def full_type_name(msg_class: type) -> str:
    """'geometry_msgs/msg/Point' for the Point class."""
    module = msg_class.__module__.split(".")
    return f"{module[0]}/msg/{msg_class.__name__}"


def clock_time_ns(data: bytes) -> int:
    """The time of a serialized rosgraph_msgs/Clock: after the 4-byte CDR encapsulation header, int32 sec and
    uint32 nanosec, in the byte order the header names (read without building a message)."""
    order = "<" if data[1] & 1 else ">"
    sec, nanosec = struct.unpack_from(order + "iI", data, 4)
    return sec * 1_000_000_000 + nanosec
