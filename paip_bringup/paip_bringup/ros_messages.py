"""Standard messages the packages build and read the same way (plans, stamps)."""
from __future__ import annotations

from collections.abc import Iterable

from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Path


def stamp_seconds(stamp: Time) -> float:
    """A builtin_interfaces/Time as seconds."""
    return stamp.sec + 1e-9 * stamp.nanosec


def path_msg(points_xy: Iterable, stamp: Time | None = None, frame_id: str = 'world',
             z_m: float = 0.0) -> Path:
    """A nav_msgs/Path through (x, y) points at height z_m, identity orientations."""
    plan = Path()
    if stamp is not None:
        plan.header.stamp = stamp
    plan.header.frame_id = frame_id
    for x, y in points_xy:
        pose = PoseStamped()
        pose.header = plan.header
        pose.pose.position.x, pose.pose.position.y = float(x), float(y)
        pose.pose.position.z = float(z_m)
        pose.pose.orientation.w = 1.0
        plan.poses.append(pose)
    return plan
