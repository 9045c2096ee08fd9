"""The whole perception pipeline without ROS: checked frames in, pool and grid out.

The node and the benchmark both drive this class, so what the benchmark measures is what the
node runs.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from paip_perception.contact_kinematics import ArmKinematics
from paip_perception.estimator import EstimatorConfig
from paip_perception.frames import EeState, ProximityScan, TactileFrame
from paip_perception.interaction import InteractionConfig, InteractionPair
from paip_perception.memory_pool import UNMODELLED, MemoryPool, PoolConfig, PoolObject
from paip_perception.observed_grid import ObservedGrid
from paip_perception.workspace import Workspace


@dataclass(frozen=True)
class ObjectView:
    """What the pool publishes about one object (fields of paip_msgs/InteractionObject)."""

    id: int
    state: int
    centroid: np.ndarray
    footprint: np.ndarray
    theta: np.ndarray
    covariance: np.ndarray
    trace: float
    samples: int
    operable: bool
    operational_cost: float


class PerceptionCore:
    """Memory pool + observed grid, fed by end-effector states, contacts and proximity scans."""

    def __init__(self, workspace: Workspace, pool_config: PoolConfig | None = None,
                 estimator_config: EstimatorConfig | None = None,
                 interaction_config: InteractionConfig | None = None,
                 unmodelled_prior_cost: float = 0.5, mark_ee_free: bool = True,
                 kinematics: ArmKinematics | None = None) -> None:
        self.workspace = workspace
        self.pool = MemoryPool(workspace, pool_config, estimator_config, interaction_config)
        self.grid = ObservedGrid(workspace, sweep_max_z_m=self.pool.config.sweep_max_z_m)
        self.unmodelled_prior_cost = unmodelled_prior_cost
        self.mark_ee_free = mark_ee_free
        self.latest_ee: EeState | None = None
        self.kinematics = kinematics

    def reset(self) -> None:
        """Empty the pool and the grid."""
        self.pool.reset()
        self.grid.reset()
        self.latest_ee = None

    def on_ee(self, ee: EeState) -> None:
        """Keep the latest EE state; the cell it occupies is seen free."""
        self.latest_ee = ee
        if self.mark_ee_free:
            self.grid.mark_free(ee.position[None, :2])

    def on_joint_state(self, names: list[str], q: np.ndarray, qd: np.ndarray) -> bool:
        """Latest joint state for the contact velocities; False when it cannot be used."""
        if self.kinematics is None:
            return False
        return self.kinematics.set_state(names, q, qd)

    def on_tactile(self, frame: TactileFrame) -> list[tuple[int, InteractionPair | None, str]]:
        """Update the pool's estimates from one tactile frame (paired with the latest states)."""
        if self.kinematics is not None and self.kinematics.has_state:
            contacts = []
            for c in frame.contacts:
                v = self.kinematics.point_velocity(c.link_name, c.point) if c.link_name else None
                contacts.append(replace(c, velocity=v))
            frame = TactileFrame(frame.stamp_s, contacts)
        return self.pool.add_contacts(frame, self.latest_ee)

    def on_proximity(self, scan: ProximityScan) -> None:
        """Sweep free space and cluster hits into the pool."""
        self.grid.add_scan(scan)
        self.pool.add_proximity(scan)

    def grid_data(self) -> np.ndarray:
        """Observed grid, int8 (height, width), row-major as OccupancyGrid wants."""
        return self.grid.render(self.pool.all_points())

    def view(self, obj: PoolObject) -> ObjectView:
        """Publishable summary of one pool object."""
        est = obj.estimator
        state = obj.state
        footprint = obj.footprint()
        operable = not est.inoperable
        cost = (self.unmodelled_prior_cost if state == UNMODELLED and operable else est.cost())
        return ObjectView(obj.id, state, obj.centroid(), footprint, est.reported_theta(),
                          est.covariance.reshape(9).copy(), est.trace, est.samples, operable,
                          float(cost))

    def views(self) -> list[ObjectView]:
        """Every pool object, by id."""
        return [self.view(o) for o in self.pool.sorted_objects()]
