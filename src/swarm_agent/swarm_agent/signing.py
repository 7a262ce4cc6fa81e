"""Signed messages, for networks without DDS security (docs/topics.md, "Signed messages").

In the manner of MAVLink 2's message signing: a swarm key (32 random bytes, a key file every agent holds), and
on each signed message (swarm_msgs/ConsensusState, swarm_msgs/MissionCommand) the signer's clock
(``signed_at_ns``), a nonce random per run of the signer (``signer_nonce``) and ``signature`` = HMAC-SHA256(key,
topic | the message's CDR bytes with an empty signature). The topic is in the MAC, so a state copied to another
agent's topic does not verify. A reader with the key takes a consensus state only if it is signed, verifies,
and is newer than the last it took from that signer run, within ``REPLAY_WINDOW_S`` of its own clock (so a
genuine state re-sent later, or one of an earlier run, is refused). Commands are taken once verified at any age
(agents relay them and a late joiner hears them late; a re-sent command is no news: the newest sequence wins).
Pure Python (hmac, secrets); no rclpy.
"""

from __future__ import annotations

import hashlib
import hmac
import os
import secrets
import stat
import time
from pathlib import Path
from typing import Any

from swarm_agent.cdr_codec import Codec

KEY_BYTES = 32
REPLAY_WINDOW_S = 2.0  # a consensus state older (or further ahead) than this on the reader's clock is refused [s]
SIGNATURE_FIELDS = ("signed_at_ns", "signer_nonce", "signature")


class KeyFileError(ValueError):
    """A key file that cannot be used (named, with the fix)."""


def new_key_file(path: Path) -> None:
    """Write a new swarm key (64 hex digits) readable by its owner only."""
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(fd, "w") as f:
        f.write(secrets.token_hex(KEY_BYTES) + "\n")


def read_key(path: str | Path) -> bytes:
    """The swarm key of a key file (64 hex digits); refused if others may read it."""
    path = Path(path)
    try:
        info = path.stat()
        text = path.read_text().strip()
    except OSError as exc:
        raise KeyFileError(f"key file {path}: cannot read it ({exc.strerror})") from exc
    if info.st_mode & (stat.S_IRWXG | stat.S_IRWXO):
        raise KeyFileError(f"key file {path}: others may read it (mode {stat.S_IMODE(info.st_mode):o}); chmod 600 {path}")
    try:
        key = bytes.fromhex(text)
    except ValueError:
        key = b""
    if len(key) != KEY_BYTES:
        raise KeyFileError(f"key file {path}: not {2 * KEY_BYTES} hex digits (scripts/swarm_key.sh FILE makes one)")
    return key


def _mac(key: bytes, topic: str, codec: Codec, fields: dict[str, Any]) -> bytes:
    unsigned = codec.encode(fields | {"signature": b""})
    return hmac.new(key, topic.encode() + b"\0" + unsigned, hashlib.sha256).digest()


class Signer:
    """Signs one node's messages with the swarm key, under a nonce of its own for this run."""

    def __init__(self, key: bytes):
        self.key, self.nonce = key, secrets.randbits(64)
        self._last_ns = 0

    def sign(self, topic: str, codec: Codec, fields: dict[str, Any], now_ns: int) -> bytes:
        """The message's bytes, signed (``fields`` without the signature fields)."""
        self._last_ns = max(now_ns, self._last_ns + 1)  # strictly increasing for a reader's replay check
        fields = fields | {"signed_at_ns": self._last_ns, "signer_nonce": self.nonce}
        return codec.encode(fields | {"signature": _mac(self.key, topic, codec, fields)})


class Verifier:
    """Checks signed messages on a node's topics; ``problem`` says why one cannot be taken (None: it can)."""

    def __init__(self, key: bytes, window_s: float = REPLAY_WINDOW_S):
        self.key, self.window_ns = key, int(window_s * 1e9)
        self._newest: dict[tuple[str, int], int] = {}  # (topic, signer nonce) -> the newest signed_at taken

    def problem(self, topic: str, codec: Codec, fields: dict[str, Any], now_ns: int | None) -> str | None:
        """``now_ns`` None: no replay check (commands)."""
        signature = bytes(fields["signature"])
        if not signature:
            return "unsigned"
        expected = _mac(self.key, topic, codec, {k: v for k, v in fields.items() if k != "signature"})
        if not hmac.compare_digest(signature, expected):
            return "bad signature"
        if now_ns is None:
            return None
        signed_at, run = fields["signed_at_ns"], (topic, fields["signer_nonce"])
        if abs(now_ns - signed_at) > self.window_ns or signed_at <= self._newest.get(run, -1):
            return "replayed or stale"
        self._newest[run] = signed_at
        return None


class Signing:
    """How a node writes and reads its signed topics: with a key, signed and verified; without one, plain."""

    def __init__(self, key: bytes | None):
        self.enabled = key is not None
        self._signer = Signer(key) if key is not None else None
        self._verifier = Verifier(key) if key is not None else None

    @staticmethod
    def from_key_file(path: str | Path | None) -> Signing:
        return Signing(read_key(path) if path else None)

    def encode(self, topic: str, codec: Codec, fields: dict[str, Any]) -> bytes:
        return codec.encode(fields) if self._signer is None else self._signer.sign(topic, codec, fields, time.time_ns())

    def problem(self, topic: str, codec: Codec, fields: dict[str, Any], replay_check: bool = True) -> str | None:
        """Why a message read on ``topic`` cannot be taken (None: it can, or there is no key)."""
        if self._verifier is None:
            return None
        return self._verifier.problem(topic, codec, fields, time.time_ns() if replay_check else None)


def main(argv: list[str] | None = None) -> int:
    import argparse
    import sys

    parser = argparse.ArgumentParser(prog="swarm_key.sh", description="Make a swarm key for signed messages.")
    parser.add_argument("file", type=Path)
    opts = parser.parse_args(argv)
    try:
        new_key_file(opts.file)
    except OSError as exc:
        print(f"error: {opts.file}: cannot write a new key there ({exc.strerror}); it must not exist yet", file=sys.stderr)
        return 2
    print(f"wrote a swarm key to {opts.file} (mode 600); give each robot a copy, and --key {opts.file}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
