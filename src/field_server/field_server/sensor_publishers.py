"""The simulator's sensor topics, per agent: what a robot's drivers would publish (docs/topics.md).

``odom`` (nav_msgs/Odometry) and ``concentration`` (swarm_msgs/Concentration) always; ``nearby_agents``
(geometry_msgs/PoseArray) for models that sense their neighbours; ``wind`` (geometry_msgs/Vector3Stamped,
world frame, m/s) with ``sensors.anemometer``. The agents read the first three, so the start-up waits for
each agent's node on them; nobody has to read the wind.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial

import numpy as np
from geometry_msgs.msg import PoseArray, Vector3Stamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.qos import QoSProfile

from field_server.truth import Measurements
from swarm_agent import conversions, topics
from swarm_agent.core.scenario import Scenario
from swarm_msgs.msg import Concentration

OdometryFields = Callable[[int, int, np.ndarray, np.ndarray, float, np.ndarray], conversions.Fields]


class SensorPublishers:
    def __init__(self, node: Node, scenario: Scenario, qos: QoSProfile, odometry_fields: OdometryFields):
        mission = scenario.mission
        n = scenario.n_agents
        self._odometry_fields = odometry_fields
        self._frames = [topics.base_frame(mission, i) for i in range(1, n + 1)]
        self._variances = np.array(scenario.world.noise.concentration_variance)
        names = [partial(topics.topic, mission, i) for i in range(1, n + 1)]
        self.odometry = [node.create_publisher(Odometry, name(topics.ODOM), qos) for name in names]
        self.concentration = [node.create_publisher(Concentration, name(topics.CONCENTRATION), qos) for name in names]
        nearby = mission.senses_nearby_agents
        self.nearby = [node.create_publisher(PoseArray, name(topics.NEARBY_AGENTS), qos) for name in names] if nearby else []
        wind = scenario.world.sensors.has_anemometer
        self.wind = [node.create_publisher(Vector3Stamped, name(topics.WIND), qos) for name in names] if wind else []

    @property
    def read_by_agents(self) -> list[list[Publisher]]:
        """Per topic, the agents' publishers (agent i at i - 1) that each agent's node must read before step 0."""
        return [self.odometry, self.concentration] + ([self.nearby] if self.nearby else [])

    def publish(self, stamp: int, m: Measurements, nearby: list[np.ndarray] | None) -> None:
        """One step's measurements ``m`` (and the proximity sensor's ``nearby`` offsets) stamped ``stamp`` [ns]."""
        frames = self._frames
        for i in range(len(frames)):
            position = m.positions[i] if m.altitudes is None else np.append(m.positions[i], m.altitudes[i])
            odometry = self._odometry_fields(stamp, i, position, m.velocities[i], m.headings[i], m.attitudes[i])
            self.odometry[i].publish(conversions.ODOMETRY.encode(odometry))
            self.concentration[i].publish(conversions.concentration(stamp, frames[i], m.concentrations[i], self._variances[i]))
            if nearby is not None:
                self.nearby[i].publish(conversions.pose_array(stamp, frames[i], nearby[i]))
            if m.winds is not None:
                self.wind[i].publish(conversions.wind(stamp, m.winds[i]))
