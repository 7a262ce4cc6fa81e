"""Signed messages (swarm_agent.signing): the key file, the MAC, the replay window; and a peer forging plausible
states of agent 2 beside a real-time swarm in process, with and without the swarm key."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import rclpy
from in_process import InProcessSwarm, in_process_swarm

from conftest import near_source
from field_server.batch import run_batch
from swarm_agent import conversions
from swarm_agent.core.scenario import load_scenario
from swarm_agent.signing import KeyFileError, Signing, Verifier, new_key_file, read_key
from swarm_msgs.msg import ConsensusState

TOPIC = "/agent_2/consensus"
DURATION_S = 15.0
SOURCE = np.array([40.0, 80.0])


def key_file(tmp_path: Path) -> Path:
    path = tmp_path / "swarm.key"
    new_key_file(path)
    return path


def test_a_key_file_is_64_hex_digits_only_its_owner_reads(tmp_path: Path) -> None:
    path = key_file(tmp_path)
    assert len(read_key(path)) == 32 and path.stat().st_mode & 0o777 == 0o600
    os.chmod(path, 0o644)
    with pytest.raises(KeyFileError, match="others may read it .* chmod 600"):
        read_key(path)
    bad = tmp_path / "bad.key"
    bad.write_text("not hex\n")
    os.chmod(bad, 0o600)
    with pytest.raises(KeyFileError, match="not 64 hex digits"):
        read_key(bad)


def test_a_signed_state_verifies_once_and_nothing_altered_copied_or_replayed_does() -> None:
    key = bytes(range(32))
    signer, reader = Signing(key), Verifier(key)
    fields = conversions.CONSENSUS.decode(conversions.CONSENSUS.encode({"agent_id": 2, "step": 7}))
    fields = {k: v for k, v in fields.items() if k not in ("signed_at_ns", "signer_nonce", "signature")}
    signed = conversions.CONSENSUS.decode(signer.encode(TOPIC, conversions.CONSENSUS, fields))
    now = signed["signed_at_ns"]
    assert reader.problem(TOPIC, conversions.CONSENSUS, signed, now) is None
    assert reader.problem(TOPIC, conversions.CONSENSUS, signed, now) == "replayed or stale"  # the same again
    assert reader.problem("/agent_3/consensus", conversions.CONSENSUS, signed, now) == "bad signature"  # another topic
    altered = signed | {"position_input.x": signed["position_input.x"] + 4.0}
    assert reader.problem(TOPIC, conversions.CONSENSUS, altered, now) == "bad signature"
    assert reader.problem(TOPIC, conversions.CONSENSUS, fields | {"signature": ()}, now) == "unsigned"
    later = conversions.CONSENSUS.decode(signer.encode(TOPIC, conversions.CONSENSUS, fields))
    assert Verifier(key).problem(TOPIC, conversions.CONSENSUS, later, now + 3_000_000_000) == "replayed or stale"
    assert Verifier(bytes(32)).problem(TOPIC, conversions.CONSENSUS, later, now) == "bad signature"  # another key


class Forger:
    """A peer on the swarm's domain: agent 2's every state again on its topic, 4 m off and its concentration
    x 1.3 under the original signature fields; and every 10th state re-sent unchanged 1 s later (a replay)."""

    def __init__(self, swarm: InProcessSwarm):
        self.node = rclpy.create_node("forger", context=swarm.context)
        swarm.add(self.node)
        self.pub = self.node.create_publisher(ConsensusState, TOPIC, 10)
        self.node.create_subscription(ConsensusState, TOPIC, self.on_state, 10, raw=True)
        self.held: list[tuple[float, bytes]] = []
        self.mine: set[bytes] = set()  # what it published (it hears itself too)
        self.sent = 0
        self.node.create_timer(0.05, self.replay)

    def on_state(self, data: bytes) -> None:
        if data in self.mine:
            return
        fields = conversions.CONSENSUS.decode(data)
        forged = fields | {
            "position_input.x": fields["position_input.x"] + 4.0,
            "position_state.x": fields["position_state.x"] + 4.0,
            "concentration_input": 1.3 * fields["concentration_input"],
            "concentration_state": 1.3 * fields["concentration_state"],
        }
        payload = conversions.CONSENSUS.encode(forged)
        self.mine.add(payload)
        self.pub.publish(payload)
        self.sent += 1
        if self.sent % 10 == 0:
            self.held.append((self.node.get_clock().now().nanoseconds / 1e9 + 1.0, data))

    def replay(self) -> None:
        now = self.node.get_clock().now().nanoseconds / 1e9
        while self.held and self.held[0][0] <= now:
            payload = self.held.pop(0)[1]
            self.mine.add(payload)
            self.pub.publish(payload)


def forged_run(tmp_path: Path, key: Path | None) -> tuple[float, dict[int, dict[str, int]], int]:
    """(the swarm's final distance to the source, the agents' ignored-message counts, states forged)."""
    scenario = near_source(tmp_path, 8.0, DURATION_S)
    parameters: dict[str, Any] = {"key_file": str(key)} if key else {}
    with in_process_swarm(scenario, realtime=True, **parameters) as swarm:
        forger = Forger(swarm)
        assert swarm.run(timeout_s=90.0) == 0
        final = float(np.linalg.norm(swarm.positions[-1].mean(axis=0) - SOURCE))
        ignored = {a.config.agent_id: dict(a._ignored) for a in swarm.agents}
    return final, ignored, forger.sent


@pytest.mark.nodes
@pytest.mark.wall_clock
@pytest.mark.duration(15)
def test_with_the_key_every_forged_or_replayed_state_is_ignored_and_the_swarm_goes_on_as_without_the_peer(
    tmp_path: Path,
) -> None:
    key = key_file(tmp_path)
    batch = run_batch(load_scenario(near_source(tmp_path, 8.0, DURATION_S)))
    undisturbed = float(np.linalg.norm(batch.positions[-1].mean(axis=0) - SOURCE))
    final, ignored, sent = forged_run(tmp_path, key)
    assert sent > 200
    for j in (1, 3, 7):  # agent 2's neighbours
        assert ignored[j].get("neighbour state: bad signature", 0) >= 0.9 * sent, ignored[j]
        assert ignored[j].get("neighbour state: replayed or stale", 0) > 10, ignored[j]
    print(f"signed: {final:.2f} m from the source after {DURATION_S:g} s (batch, no peer: {undisturbed:.2f} m), {sent} forged")
    assert abs(final - undisturbed) < 1.0, (final, undisturbed)


@pytest.mark.nodes
@pytest.mark.wall_clock
@pytest.mark.duration(15)
def test_without_the_key_the_forged_states_are_used_and_lead_the_swarm_astray(tmp_path: Path) -> None:
    batch = run_batch(load_scenario(near_source(tmp_path, 8.0, DURATION_S)))
    undisturbed = float(np.linalg.norm(batch.positions[-1].mean(axis=0) - SOURCE))
    final, ignored, sent = forged_run(tmp_path, None)
    assert sent > 200 and not any(ignored.values()), ignored
    print(f"unsigned: {final:.2f} m from the source after {DURATION_S:g} s (batch, no peer: {undisturbed:.2f} m), {sent} forged")
    assert final > undisturbed + 3.0, (final, undisturbed)
