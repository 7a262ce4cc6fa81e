"""A Foxglove WebSocket protocol client, as the Foxglove app speaks it (subprotocol foxglove.sdk.v1): reads
the server's advertisement, subscribes to channels by topic, and returns what it receives.

The test suite and the benchmark watch a live view with it; on a machine without Foxglove it tells what a
live view serves: ``python -m swarm_runtime.live_client [ws://127.0.0.1:8765] [--seconds S]`` prints each
topic's type and the messages received per second.
"""

from __future__ import annotations

import argparse
import json
import struct
import sys
import time
from dataclasses import dataclass
from typing import Any

from websockets.sync.client import ClientConnection, connect
from websockets.typing import Subprotocol

SUBPROTOCOL = Subprotocol("foxglove.sdk.v1")
MESSAGE_DATA = 0x01  # binary opcode: subscription id (u32), log time (u64), payload; little endian


@dataclass(frozen=True)
class Received:
    topic: str
    log_time_ns: int
    payload: bytes


class FoxgloveClient:
    def __init__(self, url: str, timeout_s: float = 10.0):
        self.ws: ClientConnection = connect(url, subprotocols=[SUBPROTOCOL], open_timeout=timeout_s, legacy=True)
        self.channels: dict[str, dict[str, Any]] = {}  # topic -> the advertised channel
        self._topics: dict[int, str] = {}  # subscription id -> topic
        deadline = time.monotonic() + timeout_s
        while not self.channels and time.monotonic() < deadline:
            self._handle(self.ws.recv(timeout=max(0.1, deadline - time.monotonic())))

    def _handle(self, frame: str | bytes) -> Received | None:
        if isinstance(frame, str):
            message = json.loads(frame)
            if message.get("op") == "advertise":
                self.channels |= {c["topic"]: c for c in message["channels"]}
            return None
        if frame[0] != MESSAGE_DATA:
            return None
        subscription, log_time = struct.unpack_from("<IQ", frame, 1)
        return Received(self._topics[subscription], log_time, bytes(frame[13:]))

    def subscribe(self, topics: list[str]) -> None:
        subscriptions = []
        for topic in topics:
            sid = len(self._topics) + 1
            self._topics[sid] = topic
            subscriptions.append({"id": sid, "channelId": self.channels[topic]["id"]})
        self.ws.send(json.dumps({"op": "subscribe", "subscriptions": subscriptions}))

    def receive_for(self, seconds: float) -> list[Received]:
        out = []
        deadline = time.monotonic() + seconds
        while (left := deadline - time.monotonic()) > 0:
            try:
                got = self._handle(self.ws.recv(timeout=left))
            except TimeoutError:
                break
            if got is not None:
                out.append(got)
        return out

    def close(self) -> None:
        self.ws.close()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="live_client", description="What a live view serves, per topic.")
    parser.add_argument("url", nargs="?", default="ws://127.0.0.1:8765")
    parser.add_argument("--seconds", type=float, default=5.0)
    opts = parser.parse_args(argv)
    try:
        client = FoxgloveClient(opts.url)
    except (OSError, TimeoutError) as exc:
        print(f"live_client: error: cannot connect to {opts.url}: {exc}", file=sys.stderr)
        return 1
    client.subscribe(sorted(client.channels))
    received = client.receive_for(opts.seconds)
    client.close()
    for topic in sorted(client.channels):
        count = sum(1 for r in received if r.topic == topic)
        print(f"{topic:28s} {client.channels[topic]['schemaName']:40s} {count / opts.seconds:8.1f} messages/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
