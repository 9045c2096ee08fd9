"""Standard messages the packages build and read the same way (plans, grids, stamps)."""
from __future__ import annotations

import array
from collections.abc import Iterable

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid, Path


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


def occupancy_grid_msg(values: np.ndarray, origin_xy: Iterable[float], resolution_m: float,
                       stamp: Time | None = None, frame_id: str = 'world') -> OccupancyGrid:
    """A nav_msgs/OccupancyGrid of int8 values (-1 unknown, 0 to 100), rows along y."""
    values = np.asarray(values)
    if values.ndim != 2 or values.dtype != np.int8:
        raise ValueError(f'an occupancy grid needs a 2-D int8 array, got {values.dtype} '
                         f'{values.shape}')
    msg = OccupancyGrid()
    msg.header.frame_id = frame_id
    if stamp is not None:
        msg.header.stamp = stamp
        msg.info.map_load_time = stamp
    msg.info.resolution = float(resolution_m)
    msg.info.height, msg.info.width = values.shape
    msg.info.origin.position.x, msg.info.origin.position.y = (float(v) for v in origin_xy)
    msg.info.origin.orientation.w = 1.0
    msg.data = array.array('b', np.ascontiguousarray(values).tobytes())
    return msg
