"""Message <-> array conversions of the agent package (the only place that knows field layouts)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Pose, PoseArray
from nav_msgs.msg import Odometry

from swarm_agent.core.agent import SharedState
from swarm_agent.topics import WORLD_FRAME
from swarm_msgs.msg import Concentration, ConsensusState

Vector = np.ndarray | Sequence[float]  # a position, velocity or attitude, as array or list


def stamp_from_ns(ns: int) -> Time:
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def ns_from_stamp(stamp: Time) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def yaw_from_quaternion(q: Any) -> float:
    """Heading of a planar orientation (rotation about z)."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def odometry(
    stamp_ns: int, child_frame: str, position: Vector, velocity: Vector, heading: float, yaw_rate: float = 0.0
) -> Odometry:
    """nav_msgs/Odometry in the world frame; the twist is in the child (body) frame (REP 105)."""
    m = Odometry()
    m.header.stamp = stamp_from_ns(stamp_ns)
    m.header.frame_id = WORLD_FRAME
    m.child_frame_id = child_frame
    m.pose.pose.position.x, m.pose.pose.position.y = float(position[0]), float(position[1])
    m.pose.pose.orientation.z, m.pose.pose.orientation.w = math.sin(heading / 2.0), math.cos(heading / 2.0)
    c, s = math.cos(heading), math.sin(heading)
    vx, vy = float(velocity[0]), float(velocity[1])
    m.twist.twist.linear.x, m.twist.twist.linear.y = c * vx + s * vy, -s * vx + c * vy
    m.twist.twist.angular.z = float(yaw_rate)
    return m


def odometry_arrays(m: Odometry) -> tuple[np.ndarray, np.ndarray, float]:
    """(position (2,), world-frame velocity (2,), heading) of an Odometry message."""
    heading = yaw_from_quaternion(m.pose.pose.orientation)
    bx, by = m.twist.twist.linear.x, m.twist.twist.linear.y
    if heading == 0.0:  # integrators: body frame == world frame, keep the bits exact
        velocity = np.array([bx, by])
    else:
        c, s = math.cos(heading), math.sin(heading)
        velocity = np.array([c * bx - s * by, s * bx + c * by])
    return np.array([m.pose.pose.position.x, m.pose.pose.position.y]), velocity, heading


def quaternion_from_rotation_vector(theta: Vector) -> tuple[float, float, float, float]:
    """(x, y, z, w) of the rotation by |theta| about theta/|theta| (the exponential map)."""
    theta = np.asarray(theta, float)
    angle = float(np.linalg.norm(theta))
    if angle == 0.0:
        return 0.0, 0.0, 0.0, 1.0
    axis = theta * (math.sin(angle / 2.0) / angle)
    return float(axis[0]), float(axis[1]), float(axis[2]), math.cos(angle / 2.0)


def rotation_vector_from_quaternion(q: Any) -> np.ndarray:
    """Inverse of ``quaternion_from_rotation_vector`` (the logarithm map), for rotations below 180 degrees."""
    v, w = np.array([q.x, q.y, q.z]), q.w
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


def quadrotor_odometry(stamp_ns: int, child_frame: str, position: Vector, velocity: Vector, attitude: Vector) -> Odometry:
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
    m = Odometry()
    m.header.stamp = stamp_from_ns(stamp_ns)
    m.header.frame_id = WORLD_FRAME
    m.child_frame_id = child_frame
    p = m.pose.pose.position
    p.x, p.y, p.z = (float(v) for v in position)
    o = m.pose.pose.orientation
    o.x, o.y, o.z, o.w = quaternion_from_rotation_vector(angles)
    body_v = _rotation_matrix(angles).T @ np.asarray(velocity, float)
    m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.linear.z = (float(v) for v in body_v)
    w = m.twist.twist.angular
    w.x, w.y, w.z = float(attitude[1]), float(attitude[3]), float(attitude[5])
    return m


def quadrotor_odometry_arrays(m: Odometry) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(position (3,), world velocity (3,), attitude (6,)) of a quadrotor's Odometry (inverse of the above)."""
    angles = rotation_vector_from_quaternion(m.pose.pose.orientation)
    t = m.twist.twist
    velocity = _rotation_matrix(angles) @ np.array([t.linear.x, t.linear.y, t.linear.z])
    attitude = np.array([angles[0], t.angular.x, angles[1], t.angular.y, angles[2], t.angular.z])
    pos = m.pose.pose.position
    return np.array([pos.x, pos.y, pos.z]), velocity, attitude


def concentration(stamp_ns: int, frame: str, value: float, variance: float) -> Concentration:
    m = Concentration()
    m.header.stamp = stamp_from_ns(stamp_ns)
    m.header.frame_id = frame
    m.value, m.variance = float(value), float(variance)
    return m


def consensus_state(stamp_ns: int, s: SharedState) -> ConsensusState:
    m = ConsensusState()
    m.header.stamp = stamp_from_ns(stamp_ns)
    m.header.frame_id = WORLD_FRAME
    m.agent_id, m.step = s.agent_id, s.step
    m.concentration_input, m.concentration_state = s.concentration_input, s.concentration_state
    for point, values in ((m.position_input, s.position_input), (m.position_state, s.position_state), (m.velocity, s.velocity)):
        point.x, point.y = float(values[0]), float(values[1])
        point.z = float(values[2]) if len(values) > 2 else 0.0
    m.gradient.x, m.gradient.y = float(s.gradient[0]), float(s.gradient[1])
    m.gradient_valid = bool(s.gradient_valid)
    m.formation_scale = float(s.formation_scale)
    return m


def shared_state(m: ConsensusState, dimension: int = 2) -> SharedState:
    """The SharedState of a message; ``dimension`` 3 keeps the altitude (quadrotors)."""
    return SharedState(
        agent_id=m.agent_id,
        step=m.step,
        position_input=np.array([m.position_input.x, m.position_input.y, m.position_input.z][:dimension]),
        position_state=np.array([m.position_state.x, m.position_state.y, m.position_state.z][:dimension]),
        concentration_input=m.concentration_input,
        concentration_state=m.concentration_state,
        velocity=np.array([m.velocity.x, m.velocity.y, m.velocity.z][:dimension]),
        gradient=np.array([m.gradient.x, m.gradient.y]),
        gradient_valid=m.gradient_valid,
        formation_scale=m.formation_scale,
    )


def pose_array(stamp_ns: int, frame: str, offsets: Vector) -> PoseArray:
    """Detected agents as positions relative to the sensing agent, world-aligned axes (r_j - r_i)."""
    m = PoseArray()
    m.header.stamp, m.header.frame_id = stamp_from_ns(stamp_ns), frame
    for o in np.asarray(offsets, dtype=float).reshape(-1, 2):
        p = Pose()
        p.position.x, p.position.y = float(-o[0]), float(-o[1])
        p.orientation.w = 1.0
        m.poses.append(p)
    return m


def nearby_offsets(m: PoseArray) -> np.ndarray:
    """Offsets r_i - r_j (m, 2) from a proximity PoseArray."""
    return np.array([[-p.position.x, -p.position.y] for p in m.poses]).reshape(-1, 2)
