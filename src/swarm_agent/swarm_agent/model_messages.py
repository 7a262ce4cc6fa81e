"""Each agent model's messages at the ROS edge: its command topic and type, and its odometry layout.

The one place per model that knows how its command array and its state
travel as standard ROS messages (docs/topics.md). ``for_model`` is the
registry, keyed like core.models.REGISTRY; a new model adds one class and
one line here.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import AccelStamped, PoseArray, Twist, TwistStamped, Vector3Stamped, WrenchStamped
from nav_msgs.msg import OccupancyGrid, Odometry
from rosgraph_msgs.msg import Clock
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import MarkerArray

from swarm_agent import conversions, topics
from swarm_agent.cdr_codec import codec
from swarm_agent.conversions import Fields, Vector
from swarm_agent.core import quadrotor_synthesis
from swarm_agent.core.models import Model
from swarm_agent.core.scenario import Mission
from swarm_agent.topics import CMD_ACCEL, CMD_VEL, CMD_WRENCH, WORLD_FRAME
from swarm_msgs.msg import Concentration, ConsensusState, MissionCommand, SwarmMetrics


@dataclass(frozen=True)
class OdometryReading:
    """What an Odometry message says about an agent, as the core's arrays."""

    position: np.ndarray  # (p,) [m]
    velocity: np.ndarray  # (p,) world frame [m/s]
    heading: float  # [rad]
    attitude: np.ndarray | None  # (attitude_size,) or None for models without one

    def finite(self) -> bool:
        parts = [self.position, self.velocity, np.array([self.heading])]
        return all(np.all(np.isfinite(p)) for p in parts + ([self.attitude] if self.attitude is not None else []))


class ModelMessages:
    """A planar model: Odometry with (x, y) and the heading; subclasses define the command.

    Messages travel as raw CDR (swarm_agent.cdr_codec): builders return the bytes a publisher sends
    (``*_fields`` the fields they encode), readers take a raw subscription's decoded fields."""

    command_topic: ClassVar[str]
    command_type: ClassVar[Any]
    stamped: ClassVar[bool] = True  # the command has a header (its stamp names the measurement it answers)

    def command_fields(self, stamp_ns: int, frame: str, command: np.ndarray) -> Fields:
        raise NotImplementedError

    def command_array(self, fields: Fields) -> np.ndarray:
        raise NotImplementedError

    def command_message(self, stamp_ns: int, frame: str, command: np.ndarray) -> bytes:
        return codec(self.command_type).encode(self.command_fields(stamp_ns, frame, command))

    def odometry_fields(
        self, stamp_ns: int, frame: str, position: Vector, velocity: Vector, heading: float, attitude: Vector
    ) -> Fields:
        return conversions.odometry_fields(stamp_ns, frame, position, velocity, heading)

    def odometry_reading(self, fields: Fields) -> OdometryReading:
        position, velocity, heading = conversions.odometry_arrays(fields)
        return OdometryReading(position, velocity, heading, None)


class WorldVelocityMessages(ModelMessages):
    """Single integrators: TwistStamped (v_x, v_y) in the world frame."""

    command_topic, command_type = CMD_VEL, TwistStamped

    def command_fields(self, stamp_ns: int, frame: str, command: np.ndarray) -> Fields:
        x, y = command.tolist()
        return conversions.header_fields(stamp_ns, WORLD_FRAME) | {"twist.linear.x": x, "twist.linear.y": y}

    def command_array(self, fields: Fields) -> np.ndarray:
        return np.array([fields["twist.linear.x"], fields["twist.linear.y"]])


class AccelerationMessages(ModelMessages):
    """Double integrators: AccelStamped (a_x, a_y) in the world frame."""

    command_topic, command_type = CMD_ACCEL, AccelStamped

    def command_fields(self, stamp_ns: int, frame: str, command: np.ndarray) -> Fields:
        x, y = command.tolist()
        return conversions.header_fields(stamp_ns, WORLD_FRAME) | {"accel.linear.x": x, "accel.linear.y": y}

    def command_array(self, fields: Fields) -> np.ndarray:
        return np.array([fields["accel.linear.x"], fields["accel.linear.y"]])


class BodyVelocityMessages(ModelMessages):
    """Unicycles: TwistStamped in the body frame, forward speed on linear.x and turn rate on angular.z."""

    command_topic, command_type = CMD_VEL, TwistStamped

    def command_fields(self, stamp_ns: int, frame: str, command: np.ndarray) -> Fields:
        speed, turn = command.tolist()
        return conversions.header_fields(stamp_ns, frame) | {"twist.linear.x": speed, "twist.angular.z": turn}

    def command_array(self, fields: Fields) -> np.ndarray:
        return np.array([fields["twist.linear.x"], fields["twist.angular.z"]])


class QuadrotorMessages(ModelMessages):
    """Quadrotors: WrenchStamped in the body frame (collective thrust including hover m g on force.z,
    torques), and 3-D Odometry with the attitude (conversions.quadrotor_odometry_fields)."""

    command_topic, command_type = CMD_WRENCH, WrenchStamped

    def command_fields(self, stamp_ns: int, frame: str, command: np.ndarray) -> Fields:
        thrust, roll_force, pitch_force, yaw_torque = command.tolist()
        return conversions.header_fields(stamp_ns, frame) | {
            "wrench.force.z": quadrotor_synthesis.MASS * quadrotor_synthesis.GRAVITY + thrust,
            "wrench.torque.x": quadrotor_synthesis.ARM_LENGTH * roll_force,
            "wrench.torque.y": quadrotor_synthesis.ARM_LENGTH * pitch_force,
            "wrench.torque.z": yaw_torque,
        }

    def command_array(self, fields: Fields) -> np.ndarray:
        return np.array(
            [
                fields["wrench.force.z"] - quadrotor_synthesis.MASS * quadrotor_synthesis.GRAVITY,
                fields["wrench.torque.x"] / quadrotor_synthesis.ARM_LENGTH,
                fields["wrench.torque.y"] / quadrotor_synthesis.ARM_LENGTH,
                fields["wrench.torque.z"],
            ]
        )

    def odometry_fields(
        self, stamp_ns: int, frame: str, position: Vector, velocity: Vector, heading: float, attitude: Vector
    ) -> Fields:
        return conversions.quadrotor_odometry_fields(stamp_ns, frame, position, velocity, attitude)

    def odometry_reading(self, fields: Fields) -> OdometryReading:
        position, velocity, attitude = conversions.quadrotor_odometry_arrays(fields)
        return OdometryReading(position, velocity, float(attitude[4]), attitude)


class UnstampedVelocityMessages(ModelMessages):
    """robots.unstamped_commands: a velocity model's command as plain geometry_msgs/Twist, the same fields as
    its TwistStamped without the header (so without a stamp: real time only)."""

    command_topic, command_type = CMD_VEL, Twist
    stamped = False

    def __init__(self, stamped: ModelMessages):
        self._stamped = stamped

    def command_fields(self, stamp_ns: int, frame: str, command: np.ndarray) -> Fields:
        fields = self._stamped.command_fields(stamp_ns, frame, command)
        return {name.removeprefix("twist."): v for name, v in fields.items() if name.startswith("twist.")}

    def command_array(self, fields: Fields) -> np.ndarray:
        return self._stamped.command_array({"twist." + name: v for name, v in fields.items()})


_MESSAGES: dict[str, ModelMessages] = {
    "single_integrator": WorldVelocityMessages(),
    "double_integrator": AccelerationMessages(),
    "unicycle": BodyVelocityMessages(),
    "quadrotor": QuadrotorMessages(),
}


def for_model(model: Model) -> ModelMessages:
    """The messages of ``model`` (every model of core.models.REGISTRY has an entry; tests check it)."""
    return _MESSAGES[model.name]


def for_mission(mission: Mission) -> ModelMessages:
    """The messages of the mission's model, with plain Twist commands if its robots take them."""
    messages = for_model(mission.model)
    return UnstampedVelocityMessages(messages) if mission.robots.unstamped_commands else messages


def run_topics(mission: Mission, clock: bool = True, wind: bool = False) -> dict[str, type]:
    """Every topic of a simulated run and its type (what the recorder subscribes to).

    ``clock=False`` for a real-time run, which has no /clock but a mission start; ``wind`` with anemometers."""
    messages = for_mission(mission)
    run: dict[str, type] = {topics.CLOCK: Clock} if clock else {topics.MISSION_START: Time}
    for i in range(1, mission.n_agents + 1):
        run[topics.topic(mission, i, topics.ODOM)] = Odometry
        run[topics.topic(mission, i, topics.CONCENTRATION)] = Concentration
        run[topics.topic(mission, i, topics.CONSENSUS)] = ConsensusState
        run[topics.topic(mission, i, messages.command_topic)] = messages.command_type
        run[topics.topic(mission, i, topics.GROUND_TRUTH_ODOM)] = Odometry
        if mission.senses_nearby_agents:
            run[topics.topic(mission, i, topics.NEARBY_AGENTS)] = PoseArray
        if wind:
            run[topics.topic(mission, i, topics.WIND)] = Vector3Stamped
    run |= {topics.TF: TFMessage, topics.TRUTH_POSES: PoseArray, topics.TRUTH_MARKERS: MarkerArray}
    run |= {topics.TRUTH_METRICS: SwarmMetrics, topics.TRUTH_FIELD: OccupancyGrid}
    run |= {topics.SWARM_POSES: PoseArray, topics.SWARM_MARKERS: MarkerArray}  # swarm_agent.viz_node
    run[topics.MISSION_COMMAND] = MissionCommand
    return run
