"""The topic contract between agents and whatever drives them (simulator or robots).

Names are relative to the agent's namespace, ``/agent_<id>`` unless the
mission names its robots (``robots.namespace``, e.g. ``/tb3_<id>``);
docs/topics.md is the reference for robot drivers. QoS: everything a run needs to be
deterministic is reliable, volatile, keep-last with a deep queue (lockstep
publishes each message once and waits for the answer, so nothing may be
dropped); ``/clock`` follows the ROS convention (best effort would also do).
"""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from swarm_agent.core.scenario import Mission

WORLD_FRAME = "world"

RELIABLE = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE
)
CLOCK_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE
)

# Real time: the measurement topics are sensor data (REP 2003's sensor QoS: best effort, a few samples):
# a late measurement is worth nothing, and a best-effort subscription takes reliable publishers too. Two samples,
# not REP 2003's five: an overloaded process then works through at most one old sample per topic before the
# newest. Measured the same hour, interleaved (issue 32): 50 agents at 20 Hz on 2 cores, depth 5 kept 0.94-0.95
# with 22-25 % missed, p50 237-247 ms, p99 343-413 ms; depth 2 0.97-0.98, 7-13 % missed, p50 75-76 ms, p99
# 166-180 ms; 7 agents at 100 Hz alike (missed 0-0.04 % against 0.07-0.13 %, p99 27-30 against 25-26 ms).
# Depth 1 skipped 2.3 % of the 7-agent steps.
SENSOR = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=2, reliability=ReliabilityPolicy.BEST_EFFORT, durability=DurabilityPolicy.VOLATILE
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


# Real time: the instant mission time is 0, one for the whole swarm (so mode phases switch together). Whoever
# starts the mission publishes it once (the simulator; scripts/start_mission.sh on robots); transient local, so
# an agent that starts or restarts later still gets it.
MISSION_START_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)

# Swarm commands (swarm_msgs/MissionCommand; core.swarm_command): every command a writer issued or relayed stays
# with it (transient local, 100 deep), so an agent that starts or restarts later hears them all.
MISSION_COMMAND_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=100,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)

# /tf is RELIABLE (tf2's own convention: reliable, volatile, 100 deep); the field grid is latched, as maps
# are, so a viewer that joins later still gets the newest.
GRID_QOS = MISSION_START_QOS

ODOM = "odom"  # nav_msgs/Odometry: measured pose + velocity (driver -> agent)
CONCENTRATION = "concentration"  # swarm_msgs/Concentration: field reading (driver -> agent)
NEARBY_AGENTS = "nearby_agents"  # geometry_msgs/PoseArray: proximity sensor, unicycles (driver -> agent)
WIND = "wind"  # geometry_msgs/Vector3Stamped: anemometer, world frame [m/s] (driver -> agent; sensors.anemometer)
CONSENSUS = "consensus"  # swarm_msgs/ConsensusState (agent -> neighbours)
CMD_ACCEL = "cmd_accel"  # geometry_msgs/AccelStamped: double integrators (agent -> driver)
CMD_VEL = "cmd_vel"  # geometry_msgs/TwistStamped (or Twist, robots.unstamped_commands): single integrators and unicycles
CMD_WRENCH = "cmd_wrench"  # geometry_msgs/WrenchStamped: quadrotors, body frame (agent -> driver)
COMMANDS = (CMD_ACCEL, CMD_VEL, CMD_WRENCH)
GROUND_TRUTH_ODOM = "ground_truth/odom"  # nav_msgs/Odometry: true state, simulator only, never read by agents
CLOCK = "/clock"
# What a viewer draws (swarm_agent.viz_messages; docs/topics.md): the simulator publishes them from the truth.
TF = "/tf"  # tf2_msgs/TFMessage: world -> <namespace>/base_link of every agent, every step
TRUTH_POSES = "/ground_truth/poses"  # geometry_msgs/PoseArray: the swarm, every step
TRUTH_MARKERS = "/ground_truth/markers"  # visualization_msgs/MarkerArray: source, level curve, obstacles, trails
SWARM_POSES = "/swarm/poses"  # geometry_msgs/PoseArray: the agents' measured positions (swarm_agent.viz_node)
SWARM_MARKERS = "/swarm/markers"  # visualization_msgs/MarkerArray: links, formation targets, gradient arrows, trails
TRUTH_METRICS = "/ground_truth/metrics"  # swarm_msgs/SwarmMetrics: distance to source, formation and level error
TRUTH_FIELD = "/ground_truth/field"  # nav_msgs/OccupancyGrid: the true field scaled to 0..100 (transient local)
MISSION_START = "/mission_start"  # builtin_interfaces/Time: mission t = 0 (real time; whoever starts -> agents)
MISSION_COMMAND = "/mission_command"  # swarm_msgs/MissionCommand: seek, track, pause, resume, abort (anyone -> agents)
MANY_WRITERS = (MISSION_COMMAND,)  # topics with many publishers by design (issuers and every agent's relay)


# The latched (transient-local) topics and their QoS: the recorder subscribes and the replay publishes them so.
LATCHED = {MISSION_START: MISSION_START_QOS, TRUTH_FIELD: GRID_QOS, MISSION_COMMAND: MISSION_COMMAND_QOS}


def namespace(mission: Mission, agent_id: int) -> str:
    """The namespace of agent ``agent_id`` (1-based): '/agent_3' by default, the mission's robots.namespace if named."""
    return mission.robots.namespaces[agent_id - 1]


def base_frame(mission: Mission, agent_id: int) -> str:
    """An agent's body frame, e.g. 'agent_3/base_link' (REP 105; the child frame of its odometry)."""
    return f"{namespace(mission, agent_id)[1:]}/base_link"


def period_ns(period_s: float) -> int:
    """The control period in whole nanoseconds: lockstep stamps step k at k * period_ns on both sides."""
    return int(round(period_s * 1e9))


def topic(mission: Mission, agent_id: int, name: str) -> str:
    """Absolute name of an agent's topic, e.g. '/agent_3/odom' for topic(mission, 3, ODOM)."""
    return f"{namespace(mission, agent_id)}/{name}"
