"""The raw CDR codecs (swarm_agent.cdr_codec) against rclpy's own serialisation, on random messages of every
type the hot path sends or reads: decoding rclpy's bytes gives the message's fields bit for bit, rclpy
deserialises the codec's bytes to the same message, and the bytes are rclpy's except in alignment padding
(which Fast CDR leaves unset: its content is not part of the message)."""

from __future__ import annotations

import math
import random
import struct
from typing import Any

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from geometry_msgs.msg import AccelStamped, PoseArray, Twist, TwistStamped, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock
from rosidl_parser import definition as idl
from tf2_msgs.msg import TFMessage

from swarm_agent.cdr_codec import Codec, DecodeError, codec
from swarm_msgs.msg import Concentration, ConsensusState

HOT_TYPES = [Odometry, Concentration, ConsensusState, AccelStamped, TwistStamped, Twist, WrenchStamped, Clock, Time]
HOT_TYPES += [TFMessage, PoseArray]
SPECIAL = [math.nan, math.inf, -math.inf, -0.0, 0.0, 5e-324, 1.7976931348623157e308]
INT_RANGES = {
    "int8": (-(2**7), 2**7 - 1),
    "uint8": (0, 2**8 - 1),
    "int16": (-(2**15), 2**15 - 1),
    "uint16": (0, 2**16 - 1),
    "int32": (-(2**31), 2**31 - 1),
    "uint32": (0, 2**32 - 1),
    "int64": (-(2**63), 2**63 - 1),
    "uint64": (0, 2**64 - 1),
}


def _class(t: idl.NamespacedType) -> Any:
    import importlib

    return getattr(importlib.import_module(".".join(t.namespaces)), t.name)


def _random_value(t: Any, rng: random.Random) -> Any:
    if isinstance(t, idl.NamespacedType):
        return random_message(_class(t), rng)
    if isinstance(t, idl.AbstractString):
        return "".join(rng.choice("abz_/09") for _ in range(rng.randrange(0, 13)))  # every alignment shift
    if isinstance(t, idl.Array):
        return [_random_value(t.value_type, rng) for _ in range(t.size)]
    if isinstance(t, idl.AbstractSequence):
        return [_random_value(t.value_type, rng) for _ in range(rng.randrange(0, 4))]
    name = t.typename
    if name == "boolean":
        return rng.random() < 0.5
    if name in INT_RANGES:
        return rng.randint(*INT_RANGES[name])
    value = rng.choice(SPECIAL) if rng.random() < 0.3 else rng.uniform(-1e6, 1e6)
    return struct.unpack("<f", struct.pack("<f", value))[0] if name == "float" else value


def random_message(cls: Any, rng: random.Random) -> Any:
    msg = cls()
    for name, t in zip(cls.get_fields_and_field_types(), cls.SLOT_TYPES, strict=True):
        setattr(msg, name, _random_value(t, rng))
    return msg


def fields_of(msg: Any, c: Codec) -> dict[str, Any]:
    """The codec's fields read from a message object by attribute (independent of the codec's decoding)."""
    out = {}
    for name in c.names:
        value: Any = msg
        for part in name.split("."):
            attr, _, index = part.partition("[")
            value = getattr(value, attr)
            if index:
                value = value[int(index[:-1])]
        if isinstance(value, list) and value and hasattr(value[0], "SLOT_TYPES"):
            element = codec(type(value[0]))
            value = [fields_of(v, element) for v in value]
        elif isinstance(value, (list, np.ndarray)) or type(value).__name__ == "array":
            value = tuple(value)
        out[name] = value.item() if isinstance(value, np.generic) else value
    return out


def same(a: Any, b: Any) -> bool:
    """Equal, floats bit for bit (NaN, -0)."""
    if isinstance(a, float) and isinstance(b, float):
        return struct.pack("<d", a) == struct.pack("<d", b)
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b, strict=True))
    return type(a) is type(b) and a == b


@pytest.mark.parametrize("msg_type", HOT_TYPES, ids=lambda t: t.__name__)
def test_codec_matches_rclpy_bit_for_bit(msg_type: Any) -> None:
    rng = random.Random(msg_type.__name__)
    c = codec(msg_type)
    for _ in range(200):
        msg = random_message(msg_type, rng)
        wire = serialize_message(msg)
        expected = fields_of(msg, c)
        decoded = c.decode(wire)
        assert same(decoded, expected), f"{msg_type.__name__}: decoded {decoded} != {expected}"
        ours = c.encode(expected)
        assert len(ours) == len(wire)
        assert same(fields_of(deserialize_message(ours, msg_type), c), expected)
        # Where the bytes differ, ours are zero and sit in gaps shorter than the widest alignment (8): padding.
        differ = [k for k in range(len(wire)) if ours[k] != wire[k]]
        assert all(ours[k] == 0 for k in differ)
        runs = np.split(np.array(differ), np.flatnonzero(np.diff(differ) != 1) + 1) if differ else []
        assert all(len(run) < 8 for run in runs)


def test_codec_fields_default_and_name_errors() -> None:
    c = codec(Odometry)
    wire = c.encode({"pose.pose.position.x": 2.5, "child_frame_id": "agent_3/base_link"})
    msg = deserialize_message(wire, Odometry)
    assert msg.pose.pose.position.x == 2.5 and msg.child_frame_id == "agent_3/base_link"
    assert msg.pose.pose.orientation.w == 1.0 and msg.header.frame_id == ""  # the definition's defaults
    with pytest.raises(KeyError, match="Odometry has no field 'pose.position.x'"):
        c.encode({"pose.position.x": 1.0})
    with pytest.raises(DecodeError, match="not little-endian CDR"):
        c.decode(b"\x00\x00\x00\x00" + wire[4:])
    for cut in (10, 30, len(wire) - 1):  # a payload cut short anywhere
        with pytest.raises(DecodeError, match="Odometry: a payload that does not decode"):
            c.decode(wire[:cut])
