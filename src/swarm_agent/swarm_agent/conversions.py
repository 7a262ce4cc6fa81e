"""Message <-> array conversions of the agent package (the only place that knows field layouts)."""

from __future__ import annotations

import math

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import AccelStamped, Pose, PoseArray, TwistStamped
from nav_msgs.msg import Odometry

from swarm_agent.core.agent import SharedState
from swarm_agent.topics import WORLD_FRAME
from swarm_msgs.msg import Concentration, ConsensusState


def stamp_from_ns(ns: int) -> Time:
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def ns_from_stamp(stamp: Time) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def yaw_from_quaternion(q) -> float:
    """Heading of a planar orientation (rotation about z)."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def odometry(stamp_ns: int, child_frame: str, position, velocity, heading: float, yaw_rate: float = 0.0) -> Odometry:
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
    m.position_input.x, m.position_input.y = float(s.position_input[0]), float(s.position_input[1])
    m.position_state.x, m.position_state.y = float(s.position_state[0]), float(s.position_state[1])
    m.velocity.x, m.velocity.y = float(s.velocity[0]), float(s.velocity[1])
    m.gradient.x, m.gradient.y = float(s.gradient[0]), float(s.gradient[1])
    m.gradient_valid = bool(s.gradient_valid)
    return m


def shared_state(m: ConsensusState) -> SharedState:
    return SharedState(
        agent_id=m.agent_id,
        step=m.step,
        position_input=np.array([m.position_input.x, m.position_input.y]),
        position_state=np.array([m.position_state.x, m.position_state.y]),
        concentration_input=m.concentration_input,
        concentration_state=m.concentration_state,
        velocity=np.array([m.velocity.x, m.velocity.y]),
        gradient=np.array([m.gradient.x, m.gradient.y]),
        gradient_valid=m.gradient_valid,
    )


def command_message(model: str, stamp_ns: int, frame: str, command) -> AccelStamped | TwistStamped:
    """The command of a model: AccelStamped (double integrator), TwistStamped (velocity, or v and w)."""
    if model == "double_integrator":
        a = AccelStamped()
        a.header.stamp, a.header.frame_id = stamp_from_ns(stamp_ns), WORLD_FRAME
        a.accel.linear.x, a.accel.linear.y = float(command[0]), float(command[1])
        return a
    t = TwistStamped()
    t.header.stamp = stamp_from_ns(stamp_ns)
    if model == "unicycle":  # body frame: forward speed and turn rate
        t.header.frame_id = frame
        t.twist.linear.x, t.twist.angular.z = float(command[0]), float(command[1])
    else:
        t.header.frame_id = WORLD_FRAME
        t.twist.linear.x, t.twist.linear.y = float(command[0]), float(command[1])
    return t


def command_array(model: str, m: AccelStamped | TwistStamped) -> np.ndarray:
    """Inverse of ``command_message``: (2,) acceleration, velocity or (v, w)."""
    if isinstance(m, AccelStamped):
        return np.array([m.accel.linear.x, m.accel.linear.y])
    if model == "unicycle":
        return np.array([m.twist.linear.x, m.twist.angular.z])
    return np.array([m.twist.linear.x, m.twist.linear.y])


def pose_array(stamp_ns: int, frame: str, offsets) -> PoseArray:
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
