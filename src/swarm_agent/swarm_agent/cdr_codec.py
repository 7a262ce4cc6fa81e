"""Raw CDR codecs: a message type's wire bytes <-> its fields, without building message objects.

rclpy's typed path costs, per message, a Python object built field by field, a conversion to C and the
serialisation (deserialising an Odometry: ~90 us here, against ~5 us for what a node reads of it). A
``Codec`` is built once per type from the type's own introspection (``SLOT_TYPES`` and the field names
of the generated Python class), so a changed message definition changes its codec; it encodes and
decodes exactly what ``rclpy.serialization`` does (XCDR1, little endian, the 4-byte encapsulation header;
tests/test_cdr_codec.py checks it bit for bit on random messages). The wire and the bag keep the standard
types: publishing these bytes is publishing the message.

Fields are named by their dotted path ("pose.pose.position.x"); a fixed array's elements by index
("pose.covariance[0]"); a sequence of primitives is one field holding a tuple, a sequence of messages one
field holding a list of dicts of the element type's fields.
"""

from __future__ import annotations

import importlib
import struct
from collections.abc import Mapping, Sequence
from typing import Any

from rclpy.serialization import serialize_message
from rosidl_parser import definition as idl

ENCAPSULATION = b"\x00\x01\x00\x00"  # CDR, little endian (what rmw_fastrtps writes)
HEADER = len(ENCAPSULATION)  # CDR alignment counts from the end of the encapsulation header
_FORMATS = {  # IDL basic type -> struct code
    "double": "d",
    "float": "f",
    "int64": "q",
    "uint64": "Q",
    "int32": "i",
    "uint32": "I",
    "int16": "h",
    "uint16": "H",
    "int8": "b",
    "uint8": "B",
    "boolean": "?",
}
_COUNT = struct.Struct("<I")


class DecodeError(ValueError):
    """Bytes that are not a serialized message of the codec's type."""


def _padding(offset: int, size: int) -> int:
    return -offset % size


class _Run:
    """Consecutive fixed-size primitives: one struct per alignment phase of its start (offset mod 8)."""

    def __init__(self, codes: list[str]):
        self.count = len(codes)
        self.by_phase = []
        for phase in range(8):
            fmt, offset = "<", phase
            for code in codes:
                size = struct.calcsize(code)
                pad = _padding(offset, size)
                fmt += "x" * pad + code
                offset += pad + size
            self.by_phase.append(struct.Struct(fmt))

    def decode(self, data: bytes, offset: int, out: list) -> int:
        s = self.by_phase[(offset - HEADER) & 7]
        out.extend(s.unpack_from(data, offset))
        return offset + s.size

    def encode(self, buf: bytearray, values: Sequence, at: int) -> int:
        buf += self.by_phase[(len(buf) - HEADER) & 7].pack(*values[at : at + self.count])
        return at + self.count


def _align(buf: bytearray, size: int) -> None:
    buf += bytes(_padding(len(buf) - HEADER, size))


class _String:
    count = 1

    def decode(self, data: bytes, offset: int, out: list) -> int:
        offset += _padding(offset - HEADER, 4)
        (n,) = _COUNT.unpack_from(data, offset)
        out.append(data[offset + 4 : offset + 3 + n].decode())  # n counts the terminating NUL
        return offset + 4 + n

    def encode(self, buf: bytearray, values: Sequence, at: int) -> int:
        text = values[at].encode()
        _align(buf, 4)
        buf += _COUNT.pack(len(text) + 1) + text + b"\x00"
        return at + 1


class _PrimitiveSequence:
    count = 1

    def __init__(self, code: str):
        self.code, self.size = code, struct.calcsize(code)

    def decode(self, data: bytes, offset: int, out: list) -> int:
        offset += _padding(offset - HEADER, 4)
        (n,) = _COUNT.unpack_from(data, offset)
        offset += 4
        if n:
            offset += _padding(offset - HEADER, self.size)
        out.append(struct.unpack_from(f"<{n}{self.code}", data, offset))
        return offset + n * self.size

    def encode(self, buf: bytearray, values: Sequence, at: int) -> int:
        items = values[at]
        _align(buf, 4)
        buf += _COUNT.pack(len(items))
        if len(items):
            _align(buf, self.size)
            buf += struct.pack(f"<{len(items)}{self.code}", *items)
        return at + 1


class _MessageSequence:
    count = 1

    def __init__(self, element: Codec):
        self.element = element

    def decode(self, data: bytes, offset: int, out: list) -> int:
        offset += _padding(offset - HEADER, 4)
        (n,) = _COUNT.unpack_from(data, offset)
        offset += 4
        items = []
        for _ in range(n):
            fields, offset = self.element.decode_at(data, offset)
            items.append(fields)
        out.append(items)
        return offset

    def encode(self, buf: bytearray, values: Sequence, at: int) -> int:
        items = values[at]
        _align(buf, 4)
        buf += _COUNT.pack(len(items))
        for item in items:
            self.element.encode_into(buf, item)
        return at + 1


def _message_class(t: idl.NamespacedType) -> Any:
    return getattr(importlib.import_module(".".join(t.namespaces)), t.name)


def _leaves(cls: Any, prefix: str) -> list[tuple[str, Any]]:
    """(dotted name, IDL type) of every leaf of message class ``cls``, in wire order; fixed arrays unrolled."""
    out: list[tuple[str, Any]] = []
    for name, t in zip(cls.get_fields_and_field_types(), cls.SLOT_TYPES, strict=True):
        path = prefix + name
        if isinstance(t, idl.NamespacedType):
            out += _leaves(_message_class(t), path + ".")
        elif isinstance(t, idl.Array):
            for k in range(t.size):
                element = f"{path}[{k}]"
                vt = t.value_type
                out += _leaves(_message_class(vt), element + ".") if isinstance(vt, idl.NamespacedType) else [(element, vt)]
        else:
            out.append((path, t))
    return out


class Codec:
    """Encoder and decoder of one message type's CDR bytes (see the module's docstring)."""

    def __init__(self, msg_type: Any):
        self.msg_type = msg_type
        leaves = _leaves(msg_type, "")
        if not leaves:
            raise TypeError(f"{msg_type.__name__} has no fields (not supported)")
        self.names = tuple(name for name, _ in leaves)
        self.index = {name: k for k, name in enumerate(self.names)}
        self._segments: list[Any] = []
        run: list[str] = []
        for name, t in leaves:
            if isinstance(t, idl.BasicType):
                if t.typename not in _FORMATS:
                    raise TypeError(f"{msg_type.__name__}.{name}: IDL type {t.typename} is not supported")
                run.append(_FORMATS[t.typename])
                continue
            if run:
                self._segments.append(_Run(run))
                run = []
            if isinstance(t, idl.AbstractString) and not isinstance(t, idl.AbstractWString):
                self._segments.append(_String())
            elif isinstance(t, idl.AbstractSequence) and isinstance(t.value_type, idl.NamespacedType):
                self._segments.append(_MessageSequence(codec(_message_class(t.value_type))))
            elif isinstance(t, idl.AbstractSequence) and t.value_type.typename in _FORMATS:
                self._segments.append(_PrimitiveSequence(_FORMATS[t.value_type.typename]))
            else:
                raise TypeError(f"{msg_type.__name__}.{name}: {type(t).__name__} is not supported")
        if run:
            self._segments.append(_Run(run))
        # A field not given takes the message definition's default (a Quaternion's w is 1).
        self.defaults = tuple(self.decode(serialize_message(msg_type())).values())

    def decode(self, data: bytes) -> dict[str, Any]:
        """The fields of one serialized message (as rclpy's raw subscriptions deliver it); DecodeError if the
        bytes are not one (a peer's malformed payload, say)."""
        if data[:2] != ENCAPSULATION[:2]:
            raise DecodeError(f"{self.msg_type.__name__}: not little-endian CDR (header {data[:4].hex()})")
        try:
            fields, _ = self.decode_at(data, HEADER)
        except (struct.error, UnicodeDecodeError, ValueError) as exc:
            raise DecodeError(f"{self.msg_type.__name__}: a payload that does not decode ({exc})") from None
        return fields

    def decode_at(self, data: bytes, offset: int) -> tuple[dict[str, Any], int]:
        values: list[Any] = []
        for segment in self._segments:
            offset = segment.decode(data, offset, values)
        return dict(zip(self.names, values, strict=True)), offset

    def values(self, fields: Mapping[str, Any]) -> list[Any]:
        """All leaves in wire order: ``fields`` given, the rest at the message definition's defaults."""
        values = list(self.defaults)
        index = self.index
        for name, value in fields.items():
            try:
                values[index[name]] = value
            except KeyError:
                raise KeyError(f"{self.msg_type.__name__} has no field {name!r}") from None
        return values

    def encode(self, fields: Mapping[str, Any]) -> bytes:
        """The serialized message (what ``Publisher.publish`` sends as is) of ``fields``; others default."""
        buf = bytearray(ENCAPSULATION)
        self.encode_into(buf, fields)
        return bytes(buf)

    def encode_into(self, buf: bytearray, fields: Mapping[str, Any]) -> None:
        values, at = self.values(fields), 0
        for segment in self._segments:
            at = segment.encode(buf, values, at)


_CODECS: dict[Any, Codec] = {}


def codec(msg_type: Any) -> Codec:
    """The codec of ``msg_type``, built once per process."""
    if msg_type not in _CODECS:
        _CODECS[msg_type] = Codec(msg_type)
    return _CODECS[msg_type]
