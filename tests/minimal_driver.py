"""A stand-in for real robot drivers: it only speaks the topics of docs/topics.md.

Seven single-integrator "robots" named /tb3_<i> integrate the plain
geometry_msgs/Twist on their cmd_vel at 20 Hz (wall clock) and publish
odometry and concentration with system-time stamps, best effort (sensor
data, as drivers do), in a field of its own (one Gaussian at SOURCE). Robot
1's odometry is on /tb3_1/odom_filtered (its agent remaps it). It does not
import the simulator. After RUN_S seconds it prints the start and end
positions as JSON; the RUN_S seconds are its robots' time (ticks of PERIOD) from the first command it
receives, so that the agents' start-up and a busy machine do not shorten the run (it gives up after
four times RUN_S of wall clock plus a minute). With NAN_AGENT, that agent's concentration is NaN every
tenth tick (a faulty sensor). Usage: python minimal_driver.py RUN_S [NAN_AGENT]
"""

import json
import math
import sys
import time
from functools import partial
from typing import Any

import rclpy
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from rclpy.qos import QoSProfile, ReliabilityPolicy

from swarm_msgs.msg import Concentration

N, PERIOD, SOURCE = 7, 0.05, (40.0, 40.0)
START = [(0, 0), (0, 1), (1, 1), (1, 0), (2, 0), (2, 1), (3, 0)]


def field(x: float, y: float) -> float:
    return 10.0 * math.exp(-((x - SOURCE[0]) ** 2 + (y - SOURCE[1]) ** 2) / (2 * 30.0**2))


def main() -> None:
    run_s = float(sys.argv[1])
    nan_agent = int(sys.argv[2]) if len(sys.argv) > 2 else None
    ticks = [0]
    first_command_tick: list[int | None] = [None]
    wanted = round(run_s / PERIOD)  # ticks to fly from the first command
    rclpy.init()
    node = rclpy.create_node("minimal_driver")
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    sensor = QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT)  # as robot drivers publish sensor data
    pos = [list(map(float, p)) for p in START]
    cmd = [[0.0, 0.0] for _ in range(N)]
    odom_names = ["/tb3_1/odom_filtered"] + [f"/tb3_{i + 1}/odom" for i in range(1, N)]
    odom_pubs = [node.create_publisher(Odometry, name, sensor) for name in odom_names]
    conc_pubs = [node.create_publisher(Concentration, f"/tb3_{i + 1}/concentration", sensor) for i in range(N)]

    def on_cmd(i: int, msg: Any) -> None:
        cmd[i] = [msg.linear.x, msg.linear.y]
        if first_command_tick[0] is None:
            first_command_tick[0] = ticks[0]

    def flown() -> int:
        return 0 if first_command_tick[0] is None else ticks[0] - first_command_tick[0]

    for i in range(N):
        node.create_subscription(Twist, f"/tb3_{i + 1}/cmd_vel", partial(on_cmd, i), qos)

    def tick() -> None:
        ticks[0] += 1
        stamp = node.get_clock().now().to_msg()
        for i in range(N):
            pos[i][0] += PERIOD * cmd[i][0]
            pos[i][1] += PERIOD * cmd[i][1]
            o = Odometry()
            o.header.stamp, o.header.frame_id, o.child_frame_id = stamp, "world", f"tb3_{i + 1}/base_link"
            o.pose.pose.position.x, o.pose.pose.position.y = pos[i]
            o.pose.pose.orientation.w = 1.0
            o.twist.twist.linear.x, o.twist.twist.linear.y = cmd[i]
            odom_pubs[i].publish(o)
            c = Concentration()
            c.header.stamp, c.header.frame_id, c.value = stamp, f"tb3_{i + 1}/base_link", field(*pos[i])
            if i + 1 == nan_agent and ticks[0] % 10 == 0:
                c.value = math.nan
            conc_pubs[i].publish(c)

    start = [p[:] for p in pos]
    node.create_timer(PERIOD, tick)
    deadline = time.monotonic() + 4 * run_s + 60
    while flown() < wanted and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)
    if flown() < wanted:
        sys.exit(f"minimal_driver: {flown()} of {wanted} ticks flown in time")
    print(json.dumps({"start": start, "end": pos}))
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
