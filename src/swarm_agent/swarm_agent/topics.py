"""The topic contract between agents and whatever drives them (simulator or robots).

Names are relative to the agent's namespace ``/agent_<id>``; docs/topics.md
is the reference for robot drivers. QoS: everything a run needs to be
deterministic is reliable, volatile, keep-last with a deep queue (lockstep
publishes each message once and waits for the answer, so nothing may be
dropped); ``/clock`` follows the ROS convention (best effort would also do).
"""

from __future__ import annotations

from geometry_msgs.msg import AccelStamped, PoseArray, TwistStamped, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from swarm_msgs.msg import Concentration, ConsensusState

WORLD_FRAME = "world"

RELIABLE = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE
)
CLOCK_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE
)

ODOM = "odom"  # nav_msgs/Odometry: measured pose + velocity (driver -> agent)
CONCENTRATION = "concentration"  # swarm_msgs/Concentration: field reading (driver -> agent)
NEARBY_AGENTS = "nearby_agents"  # geometry_msgs/PoseArray: proximity sensor, unicycles (driver -> agent)
CONSENSUS = "consensus"  # swarm_msgs/ConsensusState (agent -> neighbours)
CMD_ACCEL = "cmd_accel"  # geometry_msgs/AccelStamped: double integrators (agent -> driver)
CMD_VEL = "cmd_vel"  # geometry_msgs/TwistStamped: single integrators and unicycles (agent -> driver)
CMD_WRENCH = "cmd_wrench"  # geometry_msgs/WrenchStamped: quadrotors, body frame (agent -> driver)
GROUND_TRUTH_ODOM = "ground_truth/odom"  # nav_msgs/Odometry: true state, simulator only, never read by agents
CLOCK = "/clock"


def namespace(agent_id: int) -> str:
    return f"/agent_{agent_id}"


def topic(agent_id: int, name: str) -> str:
    """Absolute name of an agent's topic, e.g. topic(3, ODOM) == '/agent_3/odom'."""
    return f"{namespace(agent_id)}/{name}"


def command_topic(model: str) -> tuple[str, type]:
    """The command topic and message type of an agent model."""
    if model == "quadrotor":
        return CMD_WRENCH, WrenchStamped
    return (CMD_ACCEL, AccelStamped) if model == "double_integrator" else (CMD_VEL, TwistStamped)


def command_size(model: str) -> int:
    """Components of a model's command array (conversions.command_array)."""
    return 4 if model == "quadrotor" else 2


def run_topics(n_agents: int, model: str, clock: bool = True) -> dict[str, type]:
    """Every topic of a simulated run and its type (what the recorder subscribes to).

    ``clock=False`` for a real-time run, which has no /clock."""
    cmd, cmd_type = command_topic(model)
    topics: dict[str, type] = {CLOCK: Clock} if clock else {}
    for i in range(1, n_agents + 1):
        topics[topic(i, ODOM)] = Odometry
        topics[topic(i, CONCENTRATION)] = Concentration
        topics[topic(i, CONSENSUS)] = ConsensusState
        topics[topic(i, cmd)] = cmd_type
        topics[topic(i, GROUND_TRUTH_ODOM)] = Odometry
        if model == "unicycle":
            topics[topic(i, NEARBY_AGENTS)] = PoseArray
    return topics
