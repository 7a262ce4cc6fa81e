"""Message <-> array conversions of the agent package (the only place that knows field layouts).

The hot messages (odometry, concentration, consensus state, the proximity sensor's PoseArray) go as raw CDR
bytes both ways (swarm_agent.cdr_codec: the standard types' exact wire format, without message objects):
builders return the bytes a publisher sends, readers take the decoded fields of a raw subscription's bytes.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseArray, Vector3Stamped
from nav_msgs.msg import Odometry

from swarm_agent.cdr_codec import codec
from swarm_agent.core.agent import SharedState
from swarm_agent.core.scenario import CommandKind, SwarmCommand
from swarm_agent.topics import WORLD_FRAME
from swarm_msgs.msg import Concentration, ConsensusState, MissionCommand

Vector = np.ndarray | Sequence[float]  # a position, velocity or attitude, as array or list
Fields = dict[str, Any]  # a message's fields by dotted name (cdr_codec)
ODOMETRY, CONCENTRATION, CONSENSUS, POSE_ARRAY, WIND = (
    codec(t) for t in (Odometry, Concentration, ConsensusState, PoseArray, Vector3Stamped)
)


def stamp_from_ns(ns: int) -> Time:
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def ns_from_stamp(stamp: Time) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def header_fields(stamp_ns: int, frame: str) -> Fields:
    """A std_msgs/Header's fields (under ``header.``) at ``stamp_ns`` in ``frame``."""
    return {
        "header.stamp.sec": stamp_ns // 1_000_000_000,
        "header.stamp.nanosec": stamp_ns % 1_000_000_000,
        "header.frame_id": frame,
    }


def header_ns(fields: Fields) -> int:
    """The header stamp [ns] of a decoded message."""
    return fields["header.stamp.sec"] * 1_000_000_000 + fields["header.stamp.nanosec"]


def yaw_from_quaternion(x: float, y: float, z: float, w: float) -> float:
    """Heading of a planar orientation (rotation about z)."""
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def _orientation(odometry: Fields) -> tuple[float, float, float, float]:
    """(x, y, z, w) of an Odometry's pose orientation."""
    o = "pose.pose.orientation."
    return odometry[o + "x"], odometry[o + "y"], odometry[o + "z"], odometry[o + "w"]


def odometry_fields(
    stamp_ns: int, child_frame: str, position: Vector, velocity: Vector, heading: float, yaw_rate: float = 0.0
) -> Fields:
    """nav_msgs/Odometry in the world frame; the twist is in the child (body) frame (REP 105). A third
    position component is the altitude (z) of a planar agent that flies (a physics world's drones)."""
    c, s = math.cos(heading), math.sin(heading)
    vx, vy = float(velocity[0]), float(velocity[1])
    return header_fields(stamp_ns, WORLD_FRAME) | {
        "child_frame_id": child_frame,
        "pose.pose.position.x": float(position[0]),
        "pose.pose.position.y": float(position[1]),
        "pose.pose.position.z": float(position[2]) if len(position) > 2 else 0.0,
        "pose.pose.orientation.z": math.sin(heading / 2.0),
        "pose.pose.orientation.w": math.cos(heading / 2.0),
        "twist.twist.linear.x": c * vx + s * vy,
        "twist.twist.linear.y": -s * vx + c * vy,
        "twist.twist.angular.z": float(yaw_rate),
    }


def odometry_arrays(m: Fields) -> tuple[np.ndarray, np.ndarray, float]:
    """(position (2,), world-frame velocity (2,), heading) of an Odometry's fields."""
    heading = yaw_from_quaternion(*_orientation(m))
    bx, by = m["twist.twist.linear.x"], m["twist.twist.linear.y"]
    if heading == 0.0:  # integrators: body frame == world frame, keep the bits exact
        velocity = np.array([bx, by])
    else:
        c, s = math.cos(heading), math.sin(heading)
        velocity = np.array([c * bx - s * by, s * bx + c * by])
    return np.array([m["pose.pose.position.x"], m["pose.pose.position.y"]]), velocity, heading


def quaternion_from_rotation_vector(theta: Vector) -> tuple[float, float, float, float]:
    """(x, y, z, w) of the rotation by |theta| about theta/|theta| (the exponential map)."""
    theta = np.asarray(theta, float)
    angle = float(np.linalg.norm(theta))
    if angle == 0.0:
        return 0.0, 0.0, 0.0, 1.0
    axis = theta * (math.sin(angle / 2.0) / angle)
    return float(axis[0]), float(axis[1]), float(axis[2]), math.cos(angle / 2.0)


def rotation_vector_from_quaternion(x: float, y: float, z: float, w: float) -> np.ndarray:
    """Inverse of ``quaternion_from_rotation_vector`` (the logarithm map), for rotations below 180 degrees."""
    v = np.array([x, y, z])
    if w < 0.0:  # q and -q are the same rotation; take the short way
        v, w = -v, -w
    s = float(np.linalg.norm(v))
    if s < 1e-12:
        return 2.0 * v / w
    return v * (2.0 * math.atan2(s, w) / s)


def _rotation_matrix(theta: np.ndarray) -> np.ndarray:
    """Body-to-world rotation of a rotation vector (Rodrigues' formula)."""
    angle = float(np.linalg.norm(theta))
    if angle == 0.0:
        return np.eye(3)
    k = theta / angle
    cross = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(angle) * cross + (1.0 - math.cos(angle)) * cross @ cross


def quadrotor_odometry_fields(stamp_ns: int, child_frame: str, position: Vector, velocity: Vector, attitude: Vector) -> Fields:
    """nav_msgs/Odometry of a quadrotor: 3-D position, orientation, body-frame twist (REP 105).

    ``attitude`` = [roll, roll', pitch, pitch', yaw, yaw'], the hover model's
    small-angle states. The orientation is the rotation whose rotation vector
    is (roll, pitch, yaw) and the angular twist is (roll', pitch', yaw'): to
    first order (the model's own accuracy) these are the Z-Y-X Euler
    rotation and the body rates, and they round-trip exactly for any
    rotation below 180 degrees (Euler angles would break at 90 degrees of
    pitch, which the linear model's start-up transient can reach).
    """
    angles = np.array([attitude[0], attitude[2], attitude[4]], dtype=float)
    qx, qy, qz, qw = quaternion_from_rotation_vector(angles)
    body_v = _rotation_matrix(angles).T @ np.asarray(velocity, float)
    fields = header_fields(stamp_ns, WORLD_FRAME) | {"child_frame_id": child_frame}
    for axis, p, v in zip("xyz", position, body_v, strict=True):
        fields[f"pose.pose.position.{axis}"], fields[f"twist.twist.linear.{axis}"] = float(p), float(v)
    for axis, q, rate in zip("xyzw", (qx, qy, qz, qw), (attitude[1], attitude[3], attitude[5], None), strict=True):
        fields[f"pose.pose.orientation.{axis}"] = q
        if rate is not None:
            fields[f"twist.twist.angular.{axis}"] = float(rate)
    return fields


def quadrotor_odometry_arrays(m: Fields) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(position (3,), world velocity (3,), attitude (6,)) of a quadrotor's Odometry fields (inverse of the above)."""
    angles = rotation_vector_from_quaternion(*_orientation(m))
    linear = np.array([m["twist.twist.linear.x"], m["twist.twist.linear.y"], m["twist.twist.linear.z"]])
    velocity = _rotation_matrix(angles) @ linear
    rates = m["twist.twist.angular.x"], m["twist.twist.angular.y"], m["twist.twist.angular.z"]
    attitude = np.array([angles[0], rates[0], angles[1], rates[1], angles[2], rates[2]])
    return np.array([m["pose.pose.position.x"], m["pose.pose.position.y"], m["pose.pose.position.z"]]), velocity, attitude


def concentration(stamp_ns: int, frame: str, value: float, variance: float) -> bytes:
    return CONCENTRATION.encode(header_fields(stamp_ns, frame) | {"value": float(value), "variance": float(variance)})


_POINTS = ("position_input", "position_state", "velocity")


def consensus_state(stamp_ns: int, s: SharedState) -> Fields:
    """The fields of agent i's ConsensusState (swarm_agent.signing signs and encodes them)."""
    fields = header_fields(stamp_ns, WORLD_FRAME) | {
        "agent_id": s.agent_id,
        "step": s.step,
        "concentration_input": float(s.concentration_input),
        "concentration_state": float(s.concentration_state),
        "gradient.x": float(s.gradient[0]),
        "gradient.y": float(s.gradient[1]),
        "gradient_valid": bool(s.gradient_valid),
        "formation_scale": float(s.formation_scale),
        "command_sequence": int(s.command_sequence),
        "plume_detection_s": float(s.plume_detection_s),
        "plume_anchor.x": float(s.plume_anchor[0]),
        "plume_anchor.y": float(s.plume_anchor[1]),
        "plume_anchor_valid": bool(s.plume_anchor_valid),
        "basin_hops": int(s.basin_hops),
    }
    for name, values in zip(_POINTS, (s.position_input, s.position_state, s.velocity), strict=True):
        for axis, v in zip("xyz", values.tolist(), strict=False):  # (planar: no z)
            fields[f"{name}.{axis}"] = v
    return fields


# The numbers of a ConsensusState a neighbour's state is screened on (finite, of plausible size).
CONSENSUS_NUMBERS = (
    "concentration_input",
    "concentration_state",
    "formation_scale",
    "gradient.x",
    "gradient.y",
    "plume_detection_s",
    "plume_anchor.x",
    "plume_anchor.y",
) + tuple(f"{name}.{axis}" for name in _POINTS for axis in "xyz")


PLAUSIBLE_MAGNITUDE = 1e9  # a shared state component beyond this is not a measurement of this world


def implausible_state(sender: int, fields: Fields) -> str | None:
    """Why agent ``sender``'s ConsensusState (its fields) cannot be used, or None: another id, or numbers that are
    non-finite or beyond PLAUSIBLE_MAGNITUDE."""
    if fields["agent_id"] != sender:
        return f"agent_id {fields['agent_id']} on agent {sender}'s topic"
    numbers = [fields[name] for name in CONSENSUS_NUMBERS]
    # (a NaN or an infinity makes the sum non-finite; two C loops: the screen runs on every neighbour message)
    if not math.isfinite(sum(numbers)) or max(map(abs, numbers)) > PLAUSIBLE_MAGNITUDE:
        return "non-finite or implausibly large values"
    return None


def shared_state(m: Fields, dimension: int = 2) -> SharedState:
    """The SharedState of a ConsensusState's fields; ``dimension`` 3 keeps the altitude (quadrotors)."""
    axes = "xyz"[:dimension]
    return SharedState(
        agent_id=m["agent_id"],
        step=m["step"],
        position_input=np.array([m["position_input." + a] for a in axes]),
        position_state=np.array([m["position_state." + a] for a in axes]),
        concentration_input=m["concentration_input"],
        concentration_state=m["concentration_state"],
        velocity=np.array([m["velocity." + a] for a in axes]),
        gradient=np.array([m["gradient.x"], m["gradient.y"]]),
        gradient_valid=m["gradient_valid"],
        formation_scale=m["formation_scale"],
        command_sequence=m["command_sequence"],
        plume_detection_s=m["plume_detection_s"],
        plume_anchor=(m["plume_anchor.x"], m["plume_anchor.y"]),
        plume_anchor_valid=m["plume_anchor_valid"],
        basin_hops=m["basin_hops"],
    )


COMMAND = codec(MissionCommand)


def swarm_command(m: Fields) -> SwarmCommand | str:
    """The SwarmCommand of a MissionCommand's fields, or why it is none (an unknown kind)."""
    kind = CommandKind.from_code(m["kind"])
    if kind is None:
        return f"kind {m['kind']} is not a command kind ({', '.join(f'{k.code} {k}' for k in CommandKind)})"
    scale = m["formation_scale"] if m["formation_scale"] > 0.0 else 1.0  # (0: the message's default, as the mission)
    return SwarmCommand(m["sequence"], kind, m["switch_s"], m["psi_ref"] if kind == CommandKind.TRACK else None, scale)


def mission_command(command: SwarmCommand) -> Fields:
    """The fields of a MissionCommand (swarm_agent.signing signs and encodes them)."""
    psi_ref = command.psi_ref if command.psi_ref is not None else math.nan
    return {
        "sequence": command.sequence,
        "kind": command.kind.code,
        "switch_s": command.switch_s,
        "psi_ref": psi_ref,
        "formation_scale": command.formation_scale,
    }


def pose_array(stamp_ns: int, frame: str, offsets: Vector) -> bytes:
    """Detected agents as positions relative to the sensing agent, world-aligned axes (r_j - r_i)."""
    poses = [{"position.x": -x, "position.y": -y} for x, y in np.asarray(offsets, dtype=float).reshape(-1, 2).tolist()]
    return POSE_ARRAY.encode(header_fields(stamp_ns, frame) | {"poses": poses})


def wind(stamp_ns: int, velocity: Vector) -> bytes:
    """An anemometer's reading: the wind's velocity in the world frame [m/s] (z = 0)."""
    x, y = (float(v) for v in velocity)
    return WIND.encode(header_fields(stamp_ns, WORLD_FRAME) | {"vector.x": x, "vector.y": y})


def wind_velocity(m: Fields) -> np.ndarray:
    """The wind (2,) [m/s] of an anemometer's Vector3Stamped fields."""
    return np.array([m["vector.x"], m["vector.y"]])


def nearby_offsets(m: Fields) -> np.ndarray:
    """Offsets r_i - r_j (m, 2) from a proximity PoseArray's fields."""
    return np.array([[-p["position.x"], -p["position.y"]] for p in m["poses"]]).reshape(-1, 2)
