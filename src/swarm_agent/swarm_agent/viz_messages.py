"""Messages a ROS viewer draws (Foxglove's 3D panel, RViz): /tf, the swarm as a PoseArray, markers, a grid.

Built from the odometry the run already has (the simulator's truth, or on
robots the agents' own measured odometry), so every model's orientation
convention (model_messages) carries over unchanged. docs/topics.md lists
the topics and their rates.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from geometry_msgs.msg import Point, Pose, PoseArray
from nav_msgs.msg import OccupancyGrid
from std_msgs.msg import ColorRGBA
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import Marker, MarkerArray

from swarm_agent import conversions
from swarm_agent.cdr_codec import codec
from swarm_agent.conversions import Fields, Vector
from swarm_agent.topics import WORLD_FRAME

_HEADER = ("header.stamp.sec", "header.stamp.nanosec", "header.frame_id")
_POSE = ("position.x", "position.y", "position.z", "orientation.x", "orientation.y", "orientation.z", "orientation.w")


def tf_message(odometries: Sequence[Fields]) -> bytes:
    """One transform per odometry (its fields): its frame (world) -> its child frame (the body), at its stamp
    and pose; the TFMessage's raw CDR (swarm_agent.cdr_codec)."""
    moved = ("translation.x", "translation.y", "translation.z", "rotation.x", "rotation.y", "rotation.z", "rotation.w")
    transforms = []
    for odom in odometries:  # (fields an odometry leaves out keep the definitions' defaults)
        t = {name: odom[name] for name in _HEADER} | {"child_frame_id": odom["child_frame_id"]}
        t |= {
            "transform." + to: odom["pose.pose." + frm]
            for to, frm in zip(moved, _POSE, strict=True)
            if "pose.pose." + frm in odom
        }
        transforms.append(t)
    return codec(TFMessage).encode({"transforms": transforms})


def swarm_pose_array(stamp_ns: int, odometries: Sequence[Fields]) -> bytes:
    """The swarm in the world frame, one pose per agent in ID order (from each odometry's fields); raw CDR."""
    poses = [{name: odom["pose.pose." + name] for name in _POSE if "pose.pose." + name in odom} for odom in odometries]
    return codec(PoseArray).encode(conversions.header_fields(stamp_ns, WORLD_FRAME) | {"poses": poses})


def positions_pose_array(stamp_ns: int, positions: np.ndarray) -> PoseArray:
    """Positions (N, 2 or 3) in the world frame as a PoseArray (identity orientations)."""
    m = PoseArray()
    m.header.stamp, m.header.frame_id = conversions.stamp_from_ns(stamp_ns), WORLD_FRAME
    for p in np.asarray(positions, dtype=float):
        pose = Pose()
        pose.position = _point(p)
        pose.orientation.w = 1.0
        m.poses.append(pose)
    return m


def colour(r: float, g: float, b: float, a: float = 1.0) -> ColorRGBA:
    return ColorRGBA(r=float(r), g=float(g), b=float(b), a=float(a))


def _marker(stamp_ns: int, namespace: str, marker_id: int, kind: int, rgba: ColorRGBA) -> Marker:
    m = Marker()
    m.header.stamp, m.header.frame_id = conversions.stamp_from_ns(stamp_ns), WORLD_FRAME
    m.ns, m.id, m.type, m.action = namespace, marker_id, kind, Marker.ADD
    m.pose.orientation.w = 1.0
    m.color = rgba
    return m


def _point(xy: Vector) -> Point:
    return Point(x=float(xy[0]), y=float(xy[1]), z=float(xy[2]) if len(xy) > 2 else 0.0)


def delete_all(stamp_ns: int) -> Marker:
    """Clears the viewer's markers: each MarkerArray here starts with it and then holds the whole picture."""
    m = _marker(stamp_ns, "", 0, Marker.SPHERE, colour(0, 0, 0, 0))
    m.action = Marker.DELETEALL
    return m


def sphere(stamp_ns: int, namespace: str, marker_id: int, centre: Vector, diameter: float, rgba: ColorRGBA) -> Marker:
    m = _marker(stamp_ns, namespace, marker_id, Marker.SPHERE, rgba)
    m.pose.position = _point(centre)
    m.scale.x = m.scale.y = m.scale.z = float(diameter)
    return m


def cylinder(
    stamp_ns: int, namespace: str, marker_id: int, centre: Sequence[float], radius: float, height: float, rgba: ColorRGBA
) -> Marker:
    """An upright cylinder standing on the ground plane (an obstacle of the map)."""
    m = _marker(stamp_ns, namespace, marker_id, Marker.CYLINDER, rgba)
    m.pose.position = Point(x=float(centre[0]), y=float(centre[1]), z=height / 2.0)
    m.scale.x = m.scale.y = 2.0 * float(radius)
    m.scale.z = float(height)
    return m


def line_strip(
    stamp_ns: int, namespace: str, marker_id: int, points: Vector | np.ndarray, width: float, rgba: ColorRGBA
) -> Marker:
    """A polyline through ``points`` (K, 2 or 3)."""
    m = _marker(stamp_ns, namespace, marker_id, Marker.LINE_STRIP, rgba)
    m.scale.x = float(width)
    m.points = [_point(p) for p in np.asarray(points, dtype=float)]
    return m


def arrow(stamp_ns: int, namespace: str, marker_id: int, start: Vector, end: Vector, width: float, rgba: ColorRGBA) -> Marker:
    """An arrow from ``start`` to ``end`` (scale: shaft diameter, head diameter, head length)."""
    m = _marker(stamp_ns, namespace, marker_id, Marker.ARROW, rgba)
    m.points = [_point(start), _point(end)]
    m.scale.x, m.scale.y, m.scale.z = float(width), 2.0 * float(width), 3.0 * float(width)
    return m


def line_list(stamp_ns: int, namespace: str, marker_id: int, segments: np.ndarray, width: float, rgba: ColorRGBA) -> Marker:
    """Separate segments (K, 2, 2 or 3): the communication graph's links."""
    m = _marker(stamp_ns, namespace, marker_id, Marker.LINE_LIST, rgba)
    m.scale.x = float(width)
    m.points = [_point(p) for p in np.asarray(segments, dtype=float).reshape(-1, np.shape(segments)[-1])]
    return m


def spheres(stamp_ns: int, namespace: str, marker_id: int, centres: np.ndarray, diameter: float, rgba: ColorRGBA) -> Marker:
    """Many equal spheres in one marker (SPHERE_LIST)."""
    m = _marker(stamp_ns, namespace, marker_id, Marker.SPHERE_LIST, rgba)
    m.scale.x = m.scale.y = m.scale.z = float(diameter)
    m.points = [_point(p) for p in np.asarray(centres, dtype=float)]
    return m


def marker_array(stamp_ns: int, markers: Sequence[Marker]) -> MarkerArray:
    """The whole picture: a DELETEALL, then ``markers``."""
    return MarkerArray(markers=[delete_all(stamp_ns), *markers])


def occupancy_grid(stamp_ns: int, origin: Sequence[float], resolution: float, values: np.ndarray) -> OccupancyGrid:
    """A scalar grid (rows along y, columns along x, cell (0, 0) at ``origin``) as an OccupancyGrid, its
    range mapped linearly onto 0..100 (what map and costmap colour schemes draw)."""
    values = np.asarray(values, dtype=float)
    lo, hi = float(values.min()), float(values.max())
    scaled = np.zeros(values.shape) if hi <= lo else (values - lo) / (hi - lo)
    m = OccupancyGrid()
    m.header.stamp, m.header.frame_id = conversions.stamp_from_ns(stamp_ns), WORLD_FRAME
    m.info.map_load_time = m.header.stamp
    m.info.resolution = float(resolution)
    m.info.height, m.info.width = values.shape
    m.info.origin.position.x, m.info.origin.position.y = float(origin[0]), float(origin[1])
    m.info.origin.orientation.w = 1.0
    m.data = np.rint(100.0 * scaled).astype(np.int8).ravel().tolist()
    return m
