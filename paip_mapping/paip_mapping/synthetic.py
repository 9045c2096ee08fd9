"""Messages for the tests and the benchmark: an observed grid and a memory pool from numpy.

No rclpy: only message classes.
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from geometry_msgs.msg import Point32
from nav_msgs.msg import OccupancyGrid
from paip_msgs.msg import InteractionObject, ObjectArray

from paip_bringup.ros_messages import occupancy_grid_msg

from paip_mapping.cost_model import GridGeometry

DEFAULT_GEOMETRY = GridGeometry(0.30, 0.05, 0.55 / 100, 100, 100)


def grid_msg(grid: np.ndarray, geometry: GridGeometry = DEFAULT_GEOMETRY,
             frame_id: str = 'world') -> OccupancyGrid:
    """An OccupancyGrid carrying `grid` (int8, rows along y; flat: the geometry's shape)."""
    grid = np.asarray(grid, dtype=np.int8)
    if grid.ndim == 1:
        grid = grid.reshape(geometry.height, geometry.width)
    return occupancy_grid_msg(grid, (geometry.origin_x, geometry.origin_y), geometry.resolution,
                              frame_id=frame_id)


def box_object(object_id: int, min_xy: Sequence[float], max_xy: Sequence[float],
               theta: Sequence[float], state: int = InteractionObject.MODELLED,
               operable: bool = True) -> InteractionObject:
    """A pool object with an axis-aligned rectangular footprint."""
    (x0, y0), (x1, y1) = min_xy, max_xy
    obj = InteractionObject()
    obj.id = object_id
    obj.state = state
    obj.shape = 'box'
    obj.centroid.x, obj.centroid.y = (x0 + x1) / 2, (y0 + y1) / 2
    obj.pose.position.x, obj.pose.position.y = obj.centroid.x, obj.centroid.y
    obj.pose.orientation.w = 1.0
    obj.footprint.points = [Point32(x=float(x), y=float(y)) for x, y in
                            ((x0, y0), (x1, y0), (x1, y1), (x0, y1))]
    obj.theta = [float(v) for v in theta]
    obj.operable = operable
    return obj


def object_array(objects: Sequence[InteractionObject], frame_id: str = 'world') -> ObjectArray:
    """An ObjectArray of the given objects."""
    msg = ObjectArray()
    msg.header.frame_id = frame_id
    msg.objects = list(objects)
    return msg
