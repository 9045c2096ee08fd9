"""ROS node `cost_map`: observed grid + memory pool -> GridTopoNet -> operational cost map.

Thin layer: checks and converts messages, then calls inference.Predictor and
cost_model.build_cost_map. Publishes /paip/cost_map (reliable, transient local, depth 1) on every
accepted observed grid and at `publish_rate_hz` (recomputed when the pool changed, else the last
good map again unless one went out within the period). A grid whose geometry disagrees with the
parameters, whose data length is wrong or whose values leave -1..100 is refused with a throttled
error, one stamped before the last accepted grid (by less than `restart_jump_s`, else a sim
restart) with a throttled warning; the last good map stays.
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from builtin_interfaces.msg import Time
from nav_msgs.msg import OccupancyGrid
from paip_bringup.params import ParameterError, ParamSpec, declare_parameters
from paip_bringup.ros_messages import occupancy_grid_msg
from paip_msgs.msg import ObjectArray
from paip_bringup.paip_node import PaipNode
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from paip_mapping import cost_values as cv
from paip_mapping.cost_model import (CostModelSettings, GridGeometry, PoolObject, StampGuard,
                                     build_cost_map)
from paip_mapping.inference import Predictor, default_weights, load_model

LATCHED = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST,
                     reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
THROTTLE_S = 2.0
KEEPING = '; keeping the last good cost map'

PARAMS = (
    ParamSpec('workspace_min_xy', [0.30, 0.05], 'Workspace corner (x, y) in world, m: the '
              'cost map origin; must match the observed grid.'),
    ParamSpec('workspace_max_xy', [0.85, 0.60], 'Opposite workspace corner (x, y), m.'),
    ParamSpec('grid_size', 100, 'Cells along x (square cells; rows follow from the y extent).',
              min=8, max=2000),
    ParamSpec('geometry_tolerance_m', 1e-6, 'Allowed difference of the observed grid origin '
              'and resolution from the parameters, m.', min=0.0, max=0.01),
    ParamSpec('publish_rate_hz', 10.0, 'Rate at which the last good cost map is republished '
              '(recomputed if the pool changed).', min=0.1, max=100.0),
    ParamSpec('publish_on_grid', True, 'Also compute and publish on every accepted observed '
              'grid.'),
    ParamSpec('network_config', '8-32', 'GridTopoNet C_init-C_bot of the shipped weights.',
              choices=('4-16', '8-32', '16-64')),
    ParamSpec('weights_file', '', 'State_dict file; empty: the shipped weights of '
              'network_config from share/paip_mapping/weights.'),
    ParamSpec('inference_threads', 1, 'torch CPU threads for inference.', min=1, max=16),
    ParamSpec('occupancy_threshold', 0.5, 'Predicted probability at or above which an unseen '
              'cell is occupied.', min=0.01, max=0.99),
    ParamSpec('association_radius_m', 0.05, 'How far predicted occupancy connected to a pool '
              "object's footprint is that object's, m.", min=0.0, max=0.5),
    ParamSpec('unmodelled_prior_d', 0.5, 'Operational cost D given to occupied cells of no '
              'modelled object (unmodelled objects); 1 treats them as inoperable.',
              min=0.0, max=1.0),
    ParamSpec('unseen_as_unknown', False, 'Publish unseen, unpredicted cells as unknown (-1) '
              'instead of free (0).'),
    ParamSpec('theta_max', [400.0, 400.0, 20.0], 'Interaction limit [k N/m, c N s/m, f N] of '
              'eq. 5; must match paip_perception.'),
    ParamSpec('frame_id', 'world', 'Frame of the published cost map.'),
    ParamSpec('restart_jump_s', 1.0, 'An observed grid stamped this far before the last accepted '
              'one is a sim restart (accepted); less far back is out of order (refused), s.',
              min=0.0, max=1e6),
)


def _geometry(p) -> GridGeometry:
    if len(p.workspace_min_xy) != 2 or len(p.workspace_max_xy) != 2:
        raise ParameterError("parameters 'workspace_min_xy' / 'workspace_max_xy' refused: "
                             'two values each expected')
    (x0, y0), (x1, y1) = p.workspace_min_xy, p.workspace_max_xy
    if not (x1 > x0 and y1 > y0):
        raise ParameterError("parameter 'workspace_max_xy' refused: must exceed "
                             'workspace_min_xy on both axes')
    resolution = (x1 - x0) / p.grid_size
    return GridGeometry(float(x0), float(y0), resolution, int(p.grid_size),
                        int(round((y1 - y0) / resolution)))


def _pool_objects(msg: ObjectArray) -> tuple[list[PoolObject], int]:
    """Pool objects with finite footprints, and how many were dropped for a bad footprint."""
    objects, dropped = [], 0
    for o in msg.objects:
        xy = np.array([(p.x, p.y) for p in o.footprint.points], dtype=float).reshape(-1, 2)
        if len(xy) == 0:
            xy = np.array([[o.centroid.x, o.centroid.y]])
        if not np.all(np.isfinite(xy)):
            dropped += 1
            continue
        objects.append(PoolObject(id=int(o.id), footprint_xy=xy,
                                  theta=np.asarray(o.theta, dtype=float), state=int(o.state),
                                  operable=bool(o.operable)))
    return objects, dropped


class CostMapNode(PaipNode):
    """The `cost_map` node."""

    def __init__(self) -> None:
        super().__init__('cost_map')
        p = declare_parameters(self, PARAMS)
        self.geometry = _geometry(p)
        self.tolerance_m = p.geometry_tolerance_m
        self.publish_on_grid = p.publish_on_grid
        self.frame_id = p.frame_id
        self.stamp_guard = StampGuard(p.restart_jump_s)
        if len(p.theta_max) != 3 or min(p.theta_max) <= 0.0:
            raise ParameterError("parameter 'theta_max' refused: three positive values expected")
        self.settings = CostModelSettings(
            occupancy_threshold=p.occupancy_threshold,
            association_radius_m=p.association_radius_m,
            unmodelled_prior_d=p.unmodelled_prior_d, unseen_free_as_unknown=p.unseen_as_unknown,
            theta_max=tuple(float(v) for v in p.theta_max))
        weights = Path(p.weights_file) if p.weights_file else default_weights(p.network_config)
        if not weights.is_file():
            raise ParameterError(f"parameter 'weights_file' refused: no weights at {weights}")
        try:
            model = load_model(weights)
        except Exception as error:  # any unreadable file: torch raises many kinds
            raise ParameterError(f"parameter 'weights_file' refused: {weights} is not a "
                                 f'GridTopoNet weights file ({str(error).splitlines()[0]})'
                                 ) from None
        self.predictor = Predictor(model, threads=p.inference_threads)
        self.stamp = Time()
        self.observed: np.ndarray | None = None
        self.predicted: np.ndarray | None = None
        self.objects: list[PoolObject] = []
        self.dirty = False
        self.msg: OccupancyGrid | None = None
        self.publisher = self.create_publisher(OccupancyGrid, '/paip/cost_map', LATCHED)
        self.create_subscription(OccupancyGrid, '/paip/observed_grid', self.on_grid, LATCHED)
        self.create_subscription(ObjectArray, '/paip/objects', self.on_objects, LATCHED)
        self.period = 1.0 / p.publish_rate_hz
        self.last_publish = float('-inf')
        self.create_timer(self.period, self.on_timer)
        self.get_logger().info(
            f'cost_map: {self.geometry.width}x{self.geometry.height} grid, weights {weights} '
            f'({self.predictor.parameters} parameters)')

    def check_grid(self, msg: OccupancyGrid) -> np.ndarray | None:
        """The grid as (height, width) int8, or None (and a throttled error) when refused.

        Each kind of refusal logs from its own line, so each is throttled on its own.
        """
        info, g, log = msg.info, self.geometry, self.get_logger()
        got = GridGeometry(info.origin.position.x, info.origin.position.y, info.resolution,
                           info.width, info.height)
        if not g.agrees_with(got, self.tolerance_m):
            log.error(f'observed grid refused: geometry {info.width}x{info.height} res '
                      f'{info.resolution:.6f} origin ({got.origin_x:.4f}, {got.origin_y:.4f}), '
                      f'parameters say {g.width}x{g.height} res {g.resolution:.6f} origin '
                      f'({g.origin_x:.4f}, {g.origin_y:.4f}){KEEPING}',
                      throttle_duration_sec=THROTTLE_S)
            return None
        data = np.frombuffer(msg.data, dtype=np.int8) if len(msg.data) else np.empty(0, np.int8)
        if data.size != g.width * g.height:
            log.error(f'observed grid refused: {data.size} cells for a {g.width}x{g.height} '
                      f'grid{KEEPING}', throttle_duration_sec=THROTTLE_S)
            return None
        if data.size and (data.min() < -1 or data.max() > 100):
            log.error(f'observed grid refused: values outside -1..100 (min {data.min()}, max '
                      f'{data.max()}){KEEPING}', throttle_duration_sec=THROTTLE_S)
            return None
        stamp_s = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
        verdict = self.stamp_guard.check(stamp_s)
        if verdict == 'out_of_order':
            log.warning(f'observed grid refused: stamp {stamp_s:.3f} s is older than the last '
                        f'accepted {self.stamp_guard.last_s:.3f} s (out of order){KEEPING}',
                        throttle_duration_sec=THROTTLE_S)
            return None
        if verdict == 'time_reset':
            log.info(f'observed grid: time jumped back to {stamp_s:.3f} s: sim restart')
        return data.reshape(g.height, g.width).copy()

    def on_grid(self, msg: OccupancyGrid) -> None:
        """Accept or refuse an observed grid; predict and publish when accepted."""
        grid = self.check_grid(msg)
        if grid is None:
            return
        self.observed = grid
        self.predicted = self.predictor.predict(grid)
        self.stamp = msg.header.stamp
        self.dirty = True
        if self.publish_on_grid:
            self.update_and_publish()

    def on_objects(self, msg: ObjectArray) -> None:
        """Keep the latest memory pool; the next tick recomputes the costs."""
        objects, dropped = _pool_objects(msg)
        if dropped:
            self.get_logger().warning(f'{dropped} pool objects with non-finite footprints '
                                      'ignored', throttle_duration_sec=THROTTLE_S)
        self.objects = objects
        self.dirty = True

    def on_timer(self) -> None:
        """Recompute if anything changed, else republish the last good map.

        The republish is skipped when a map went out within the last period: grids arriving
        faster than the timer then set the rate.
        """
        if self.dirty:
            self.update_and_publish()
        elif self.msg is not None and time.monotonic() - self.last_publish >= 0.9 * self.period:
            self.publish(self.msg)

    def update_and_publish(self) -> None:
        """Build the cost map from the current inputs and publish it."""
        if self.observed is None:
            return
        started = time.perf_counter()
        result = build_cost_map(self.observed, self.predicted, self.objects, self.geometry,
                                self.settings)
        self.msg = self.to_msg(result.cost)
        self.dirty = False
        self.publish(self.msg)
        self.get_logger().debug(f'cost map built in {(time.perf_counter() - started) * 1e3:.1f}'
                                ' ms', throttle_duration_sec=THROTTLE_S)

    def publish(self, msg: OccupancyGrid) -> None:
        """Publish and note when (for the timer's republish rule)."""
        self.publisher.publish(msg)
        self.last_publish = time.monotonic()

    def to_msg(self, cost: np.ndarray) -> OccupancyGrid:
        """OccupancyGrid from the int8 cost grid, data copied as one buffer."""
        assert cost.dtype == np.int8 and cost.min() >= cv.UNKNOWN and cost.max() <= cv.INOPERABLE
        g = self.geometry
        msg = occupancy_grid_msg(cost.reshape(g.height, g.width), (g.origin_x, g.origin_y),
                                 g.resolution, self.stamp, self.frame_id)
        msg.info.map_load_time = self.get_clock().now().to_msg()
        return msg


def main(args: list[str] | None = None) -> int:
    """Executable `cost_map`."""
    from paip_bringup.node_main import run_node

    return run_node(CostMapNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
