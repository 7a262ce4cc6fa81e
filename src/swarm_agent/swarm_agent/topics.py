"""The topic contract between agents and whatever drives them (simulator or robots).

Names are relative to the agent's namespace ``/agent_<id>``; docs/topics.md
is the reference for robot drivers. QoS: everything a run needs to be
deterministic is reliable, volatile, keep-last with a deep queue (lockstep
publishes each message once and waits for the answer, so nothing may be
dropped); ``/clock`` follows the ROS convention (best effort would also do).
"""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

WORLD_FRAME = "world"

RELIABLE = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE
)
CLOCK_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE
)

# Real time: the measurement topics are sensor data (REP 2003's sensor QoS: best effort, a few samples):
# a late measurement is worth nothing, and a best-effort subscription takes reliable publishers too.
SENSOR = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=5, reliability=ReliabilityPolicy.BEST_EFFORT, durability=DurabilityPolicy.VOLATILE
)


def measurement_qos(realtime: bool) -> QoSProfile:
    """The QoS of odom, concentration and nearby_agents: lockstep's lossless RELIABLE, or SENSOR in real time."""
    return SENSOR if realtime else RELIABLE


def control_subscription_qos(realtime: bool) -> QoSProfile:
    """How the swarm's nodes subscribe to consensus states and commands: RELIABLE in lockstep; best effort in
    real time, where each is superseded by the next within a period and a reliable reader would hold the newer
    ones back behind the repair of a lost one (measured: 1.6 s median latency at 20 % loss). Their publishers
    stay RELIABLE, so a driver's reliable cmd_vel subscription still matches; a best-effort reader of a
    reliable writer gets best-effort delivery."""
    return SENSOR if realtime else RELIABLE


ODOM = "odom"  # nav_msgs/Odometry: measured pose + velocity (driver -> agent)
CONCENTRATION = "concentration"  # swarm_msgs/Concentration: field reading (driver -> agent)
NEARBY_AGENTS = "nearby_agents"  # geometry_msgs/PoseArray: proximity sensor, unicycles (driver -> agent)
CONSENSUS = "consensus"  # swarm_msgs/ConsensusState (agent -> neighbours)
CMD_ACCEL = "cmd_accel"  # geometry_msgs/AccelStamped: double integrators (agent -> driver)
CMD_VEL = "cmd_vel"  # geometry_msgs/TwistStamped: single integrators and unicycles (agent -> driver)
CMD_WRENCH = "cmd_wrench"  # geometry_msgs/WrenchStamped: quadrotors, body frame (agent -> driver)
COMMANDS = (CMD_ACCEL, CMD_VEL, CMD_WRENCH)
GROUND_TRUTH_ODOM = "ground_truth/odom"  # nav_msgs/Odometry: true state, simulator only, never read by agents
CLOCK = "/clock"


def namespace(agent_id: int) -> str:
    return f"/agent_{agent_id}"


def base_frame(agent_id: int) -> str:
    """An agent's body frame, e.g. base_frame(3) == 'agent_3/base_link' (REP 105; the child frame of its odometry)."""
    return f"agent_{agent_id}/base_link"


def period_ns(period_s: float) -> int:
    """The control period in whole nanoseconds: lockstep stamps step k at k * period_ns on both sides."""
    return int(round(period_s * 1e9))


def topic(agent_id: int, name: str) -> str:
    """Absolute name of an agent's topic, e.g. topic(3, ODOM) == '/agent_3/odom'."""
    return f"{namespace(agent_id)}/{name}"
