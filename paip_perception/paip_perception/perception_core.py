"""The whole perception pipeline without ROS: checked frames in, pool and grid out.

The node and the benchmark both drive this class, so what the benchmark measures is what the
node runs.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from paip_perception.contact_kinematics import ArmKinematics
from paip_perception.estimator import EstimatorConfig
from paip_perception.frames import EeState, ProximityScan, TactileFrame
from paip_perception.interaction import InteractionConfig, InteractionPair
from paip_perception.memory_pool import UNMODELLED, MemoryPool, PoolConfig, PoolObject
from paip_perception.observed_grid import ObservedGrid
from paip_perception.stamped_history import StampedHistory
from paip_perception.workspace import Workspace

JointState = tuple[list[str], np.ndarray, np.ndarray]   # names, q (rad), q_dot (rad/s)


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
    displacement: np.ndarray = field(default_factory=lambda: np.zeros(2))   # pushed, world m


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
        self.kinematics = kinematics
        # each skin frame is paired with the arm states of its own instant (stamped_history.py)
        self.ee_history: StampedHistory[EeState] = StampedHistory()
        self.joint_history: StampedHistory[JointState] = StampedHistory()

    def reset(self) -> None:
        """Empty the pool and the grid."""
        self.pool.reset()
        self.grid.reset()
        self.ee_history.clear()
        self.joint_history.clear()

    @property
    def latest_ee(self) -> EeState | None:
        """The newest EE state received."""
        return self.ee_history.latest

    def on_ee(self, ee: EeState) -> None:
        """Keep the EE state for the skin frames of its instant; its cell is seen free."""
        self.ee_history.add(ee.stamp_s, ee)
        if self.mark_ee_free:
            self.grid.mark_free(ee.position[None, :2])

    def on_joint_state(self, names: list[str], q: np.ndarray, qd: np.ndarray,
                       stamp_s: float) -> bool:
        """Keep a joint state for the contact velocities; False when it cannot be used."""
        if self.kinematics is None or not self.kinematics.usable(names, q, qd):
            return False
        self.joint_history.add(stamp_s, (list(names), np.asarray(q, float),
                                         np.asarray(qd, float)))
        return True

    def on_tactile(self, frame: TactileFrame) -> list[tuple[int, InteractionPair | None, str]]:
        """Update the pool's estimates from one tactile frame, with the states of its instant."""
        joints = self.joint_history.at(frame.stamp_s) if frame.contacts else None
        if self.kinematics is not None and joints is not None:   # no contact: nothing to set
            self.kinematics.set_state(*joints)
            contacts = []
            for c in frame.contacts:
                v = self.kinematics.point_velocity(c.link_name, c.point) if c.link_name else None
                contacts.append(replace(c, velocity=v))
            frame = TactileFrame(frame.stamp_s, contacts)
        return self.pool.add_contacts(frame, self.ee_history.at(frame.stamp_s))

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
                          float(cost), obj.displacement.copy())

    def views(self) -> list[ObjectView]:
        """Every pool object, by id."""
        return [self.view(o) for o in self.pool.sorted_objects()]
