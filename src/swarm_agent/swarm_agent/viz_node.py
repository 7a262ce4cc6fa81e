"""The swarm as its agents see it, for a viewer (Foxglove, RViz): ``python -m swarm_agent.viz_node MISSION``.

It needs no simulator and no truth, so it runs beside real robots as well
as in a simulated run (``run_swarm.sh --agent-view``). It subscribes, best
effort (it never holds an agent back), to every agent's ``consensus`` topic,
which carries what the agent shares: its measured position, velocity and
gradient estimate. Every VIEW_PERIOD_S of its clock (simulated time with
``--ros-args -p use_sim_time:=true``, as the launcher runs it in lockstep)
it publishes, once every agent has been heard from:

- ``/swarm/poses`` (geometry_msgs/PoseArray): the agents' measured
  positions, in ID order (the newest heard of each);
- ``/swarm/markers`` (visualization_msgs/MarkerArray): a DELETEALL, then
  ``links`` (the communication graph), ``targets`` (each agent's formation
  target: where its formation term vanishes with its neighbours held,
  control.formation_targets), ``gradients`` (an arrow along each
  agent's normalised gradient estimate) and ``trails`` (the last
  TRAIL_SAMPLES measured positions, one sample per period).
"""

from __future__ import annotations

import argparse
import sys
from functools import partial

import numpy as np
import rclpy
from geometry_msgs.msg import PoseArray
from rclpy.node import Node
from visualization_msgs.msg import MarkerArray

from swarm_agent import conversions, exit_codes, topics
from swarm_agent import viz_messages as viz
from swarm_agent.core.agent import SharedState
from swarm_agent.core.control import formation_targets, normalised
from swarm_agent.core.errors import ScenarioError
from swarm_agent.core.graph import SwarmGraph
from swarm_agent.core.scenario import load_mission
from swarm_agent.spinning import init_without_signal_handlers, spin_until
from swarm_msgs.msg import ConsensusState

VIEW_PERIOD_S = 0.5
TRAIL_SAMPLES = 120  # a minute at VIEW_PERIOD_S
GRADIENT_ARROW_M = 3.0
LINK_RGBA = (0.2, 0.2, 0.2, 0.6)
TARGET_RGBA = (0.1, 0.4, 0.9, 0.8)
GRADIENT_RGBA = (0.95, 0.55, 0.0, 1.0)
TRAIL_RGBA = (0.3, 0.3, 0.8, 0.7)


class VizNode(Node):
    def __init__(self, mission_file: str):
        super().__init__("swarm_viz", start_parameter_services=False, enable_rosout=False)
        self.mission = load_mission(mission_file)
        m = self.mission
        self.graph = SwarmGraph.from_adjacency(m.adjacency())
        self.offsets = np.array(m.offsets, dtype=float)
        self.dimension = m.model.position_dimension
        self.latest: dict[int, SharedState] = {}
        self.trails: list[np.ndarray] = []
        self.edges = np.array(m.edges, dtype=int).reshape(-1, 2) - 1
        self.poses_pub = self.create_publisher(PoseArray, topics.SWARM_POSES, topics.RELIABLE)
        self.markers_pub = self.create_publisher(MarkerArray, topics.SWARM_MARKERS, topics.RELIABLE)
        for i in range(1, m.n_agents + 1):
            self.create_subscription(
                ConsensusState, topics.topic(m, i, topics.CONSENSUS), partial(self.on_state, i), topics.SENSOR, raw=True
            )
        self.create_timer(VIEW_PERIOD_S, self.publish_view)

    def on_state(self, agent_id: int, data: bytes) -> None:
        self.latest[agent_id] = conversions.shared_state(conversions.CONSENSUS.decode(data), self.dimension)

    def publish_view(self) -> None:
        n = self.mission.n_agents
        if len(self.latest) < n:
            return
        stamp = self.get_clock().now().nanoseconds
        states = [self.latest[i] for i in range(1, n + 1)]
        positions = np.array([s.position_input for s in states])
        self.trails = [*self.trails[-(TRAIL_SAMPLES - 1) :], positions]
        self.poses_pub.publish(viz.positions_pose_array(stamp, positions))
        self.markers_pub.publish(viz.marker_array(stamp, self.markers(stamp, states, positions)))

    def markers(self, stamp: int, states: list[SharedState], positions: np.ndarray) -> list:
        out = [viz.line_list(stamp, "links", 0, positions[self.edges], 0.1, viz.colour(*LINK_RGBA))]
        if self.mission.free_spacing is None:  # a free formation (docs/beyond.md) has no targets
            scales = np.array([s.formation_scale for s in states])  # the adaptive scale (docs/beyond.md), 1 without it
            targets = formation_targets(positions, scales[:, None] * self.offsets, self.graph)
            out.append(viz.spheres(stamp, "targets", 0, targets, 0.6, viz.colour(*TARGET_RGBA)))
        for i, (s, p) in enumerate(zip(states, positions, strict=True)):
            if s.gradient_valid and np.any(s.gradient):
                direction = np.zeros(len(p))
                direction[:2] = GRADIENT_ARROW_M * normalised(s.gradient)
                out.append(viz.arrow(stamp, "gradients", i + 1, p, p + direction, 0.2, viz.colour(*GRADIENT_RGBA)))
        if len(self.trails) > 1:  # a line needs two points
            trail = np.array(self.trails)  # (K, N, p)
            out += [
                viz.line_strip(stamp, "trails", i + 1, trail[:, i], 0.1, viz.colour(*TRAIL_RGBA)) for i in range(trail.shape[1])
            ]
        return out


def main(argv: list[str] | None = None) -> int:
    args = rclpy.utilities.remove_ros_args(argv if argv is not None else sys.argv)
    parser = argparse.ArgumentParser(prog="swarm_viz", description="The swarm as its agents see it, for a viewer.")
    parser.add_argument("mission_file", help="a mission file, or a scenario file (its mission is used)")
    opts = parser.parse_args(args[1:])
    stop = init_without_signal_handlers(argv)
    try:
        node = VizNode(opts.mission_file)
    except ScenarioError as exc:
        print(f"swarm_viz: error: {exc}", file=sys.stderr)
        rclpy.try_shutdown()
        return exit_codes.BAD_INPUT
    print("ready", flush=True)
    spin_until(node, stop)
    return exit_codes.OK


if __name__ == "__main__":
    sys.exit(main())
