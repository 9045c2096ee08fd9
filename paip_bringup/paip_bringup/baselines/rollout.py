"""Rollouts for the simulation-based baseline (paper ref. [13]) in a private PyBullet client.

The scene is what the robot CURRENTLY PERCEIVES, not the truth: each memory-pool object becomes
an extruded convex prism of its perceived footprint (a partial contour early on, so the copy is
as wrong as the perception), built with paip_sim_bridge's own world code (same cabinet, same
object physics: a planar spring-damper -k (p - p_rest) - c v and friction mu m g = f). Modelled
objects get their estimated theta; unmodelled (or still estimating) ones are assumed movable
with a default mass and friction; inoperable ones are static bodies. The arm is replaced by a
pushing probe: a frictionless cylinder at the end-effector height, dragged along the candidate
path by a fixed constraint whose force is capped (a compliant arm that can be stopped).

A rollout reports the largest contact force on the probe, contacts with inoperable objects,
how far the probe lagged behind the path (stopped = blocked), how far each object was pushed,
and where the probe ended. It stops early at the first violation, which is what makes checking
many candidates affordable.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
import pybullet as pb

from paip_perception.geometry import convex_hull, polygon_centroid
from paip_sim_bridge.scenario import GRAVITY_M_S2, ObjectSpec
from paip_sim_bridge.world import CabinetGeometry, ObjectDynamics, create_cabinet, create_object

MIN_FOOTPRINT_RADIUS_M = 0.01
UNMODELLED, ESTIMATING, MODELLED = 0, 1, 2


@dataclass
class PerceivedObject:
    """One memory-pool object as the planner sees it (world, m)."""

    id: int
    footprint: np.ndarray          # (N, 2) perceived contour in the shelf plane
    state: int = UNMODELLED        # paip_msgs/InteractionObject state constant
    theta: tuple[float, float, float] = (0.0, 0.0, 0.0)
    operable: bool = True


@dataclass(frozen=True)
class RolloutConfig:
    """Private simulation and probe; forces in N, distances in m, times in s."""

    time_step_s: float = 1.0 / 60.0
    solver_iterations: int = 10
    probe_radius_m: float = 0.03
    probe_height_m: float = 0.08
    probe_z_m: float = 0.10              # end-effector height above the shelf
    probe_speed_m_s: float = 0.05        # as the controller moves the arm
    probe_max_force_n: float = 40.0      # what the constraint may pull with
    force_limit_n: float = 15.0          # a rollout contact force above this rejects the path
    inoperable_contact_n: float = 0.5    # any contact with an inoperable object above this
    max_tracking_error_m: float = 0.03   # probe further behind the path = blocked
    grace_distance_m: float = 0.03       # violations ignored this close to the start
    settle_time_s: float = 0.5           # at the goal, before measuring the end state
    goal_tolerance_m: float = 0.01
    object_height_m: float = 0.20        # perceived footprints are extruded this high
    default_mass_kg: float = 0.5
    default_friction_n: float = 2.0      # f assumed for unmodelled objects
    min_mass_kg: float = 0.05
    workspace_min_xy: tuple[float, float] = (0.30, 0.05)
    workspace_max_xy: tuple[float, float] = (0.85, 0.60)


@dataclass
class RolloutOutcome:
    """What one candidate did in the private simulation."""

    valid: bool
    reason: str = ''
    max_force_n: float = 0.0
    touched_inoperable: list[int] = field(default_factory=list)
    blocked_by: int | None = None
    pushed_m: dict[int, float] = field(default_factory=dict)
    final_error_m: float = math.inf
    max_tracking_error_m: float = 0.0
    steps: int = 0
    time_s: float = 0.0

    @property
    def total_push_m(self) -> float:
        """Sum of the planar displacements of every object."""
        return float(sum(self.pushed_m.values()))


def object_spec(obj: PerceivedObject, cfg: RolloutConfig) -> ObjectSpec:
    """The perceived object as a paip_sim_bridge ObjectSpec (an extruded convex prism)."""
    hull = convex_hull(np.asarray(obj.footprint, dtype=float).reshape(-1, 2))
    centre = polygon_centroid(hull)
    if len(hull) < 3 or _area(hull) < 1e-6:
        angles = np.linspace(0.0, 2.0 * math.pi, 8, endpoint=False)
        radius = max(MIN_FOOTPRINT_RADIUS_M, float(np.max(np.linalg.norm(hull - centre, axis=1))))
        hull = centre + radius * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    fixed = not obj.operable
    if obj.state == MODELLED:
        k, c, f = (float(v) for v in obj.theta)
    else:
        k, c, f = 0.0, 0.0, cfg.default_friction_n
    # Explicit damping is stable when c dt / m < 2: raise the mass as the scenario does.
    mass = max(cfg.default_mass_kg, cfg.min_mass_kg, 2.0 * c * cfg.time_step_s)
    f = max(f, 1e-3)
    return ObjectSpec(id=int(obj.id), shape='irregular', xy=[float(centre[0]), float(centre[1])],
                      yaw=0.0, dims=[cfg.object_height_m], mass_kg=mass, theta=[k, c, f],
                      fixed=fixed, vertices=(hull - centre).tolist())


def _area(poly: np.ndarray) -> float:
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


class RolloutWorld:
    """One private DIRECT client: load a perceived scene, then roll candidates out in it."""

    def __init__(self, cfg: RolloutConfig | None = None):
        self.cfg = cfg or RolloutConfig()
        self.cid = pb.connect(pb.DIRECT)
        self._state: int | None = None
        self._probe = -1
        self._constraint = -1
        self._start = np.zeros(2)
        self._bodies: dict[int, int] = {}
        self._static_ids: set[int] = set()
        self._dynamics: ObjectDynamics | None = None
        self._rest: dict[int, np.ndarray] = {}

    def close(self) -> None:
        """Disconnect the private client."""
        if self.cid >= 0:
            pb.disconnect(physicsClientId=self.cid)
            self.cid = -1

    def load(self, objects: list[PerceivedObject], start_xy: np.ndarray) -> None:
        """Build the cabinet, the perceived objects and the probe at the start; save that state."""
        cfg, cid = self.cfg, self.cid
        pb.resetSimulation(physicsClientId=cid)
        pb.setGravity(0.0, 0.0, -GRAVITY_M_S2, physicsClientId=cid)
        pb.setPhysicsEngineParameter(fixedTimeStep=cfg.time_step_s,
                                     numSolverIterations=cfg.solver_iterations,
                                     physicsClientId=cid)
        create_cabinet(cid, CabinetGeometry(tuple(cfg.workspace_min_xy),
                                            tuple(cfg.workspace_max_xy)), visual=False)
        specs = [object_spec(o, cfg) for o in objects]
        self._bodies = {s.id: create_object(cid, s, visual=False, dynamics=True) for s in specs}
        self._static_ids = {s.id for s in specs if s.fixed}
        self._dynamics = ObjectDynamics(cid, specs, self._bodies)
        self._body_to_id = {b: i for i, b in self._bodies.items()}
        self._start = np.asarray(start_xy, dtype=float).reshape(2)
        self._make_probe()
        self._rest = {i: self._xy(b) for i, b in self._bodies.items()}
        self._state = pb.saveState(physicsClientId=cid)

    def _make_probe(self) -> None:
        cfg, cid = self.cfg, self.cid
        col = pb.createCollisionShape(pb.GEOM_CYLINDER, radius=cfg.probe_radius_m,
                                      height=cfg.probe_height_m, physicsClientId=cid)
        position = [*self._start, cfg.probe_z_m]
        self._probe = pb.createMultiBody(0.1, col, -1, basePosition=position,
                                         physicsClientId=cid)
        pb.changeDynamics(self._probe, -1, lateralFriction=0.0, spinningFriction=0.0,
                          rollingFriction=0.0, physicsClientId=cid)
        self._constraint = pb.createConstraint(
            self._probe, -1, -1, -1, pb.JOINT_FIXED, [0, 0, 0], [0, 0, 0], position,
            physicsClientId=cid)
        pb.changeConstraint(self._constraint, position, maxForce=self.cfg.probe_max_force_n,
                            physicsClientId=cid)

    def _xy(self, body: int) -> np.ndarray:
        return np.array(pb.getBasePositionAndOrientation(body, physicsClientId=self.cid)[0][:2])

    def rollout(self, path_xy: np.ndarray) -> RolloutOutcome:
        """Drag the probe along the polyline (world, m) from the saved state; say what happened."""
        if self._state is None:
            raise RuntimeError('load() a scene before rolling out')
        t0 = time.perf_counter()
        cfg, cid = self.cfg, self.cid
        pb.restoreState(self._state, physicsClientId=cid)
        spacing = cfg.probe_speed_m_s * cfg.time_step_s
        targets = _resample(np.asarray(path_xy, dtype=float), spacing)
        settle = int(math.ceil(cfg.settle_time_s / cfg.time_step_s))
        out = RolloutOutcome(valid=True)
        travelled = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(targets, axis=0),
                                                                    axis=1))])
        goal = targets[-1]
        for step in range(len(targets) + settle):
            target = targets[min(step, len(targets) - 1)]
            pb.changeConstraint(self._constraint, [*target, cfg.probe_z_m],
                                maxForce=cfg.probe_max_force_n, physicsClientId=cid)
            self._dynamics.apply()
            pb.stepSimulation(physicsClientId=cid)
            out.steps = step + 1
            if travelled[min(step, len(targets) - 1)] < cfg.grace_distance_m:
                continue
            if self._check_step(out, target):
                break
        probe = self._xy(self._probe)
        out.final_error_m = float(np.linalg.norm(probe - goal))
        out.pushed_m = {i: float(np.linalg.norm(self._xy(b) - self._rest[i]))
                        for i, b in self._bodies.items()}
        if out.valid and out.final_error_m > cfg.goal_tolerance_m:
            out.valid, out.reason = False, f'ended {out.final_error_m:.3f} m from the goal'
        out.time_s = time.perf_counter() - t0
        return out

    def _check_step(self, out: RolloutOutcome, target: np.ndarray) -> bool:
        """Update the outcome with this step's contacts and lag; True at the first violation."""
        cfg, cid = self.cfg, self.cid
        forces: dict[int, float] = {}
        for contact in pb.getContactPoints(bodyA=self._probe, physicsClientId=cid):
            forces[contact[2]] = forces.get(contact[2], 0.0) + contact[9]
        for body, force in forces.items():
            out.max_force_n = max(out.max_force_n, force)
            obj = self._body_to_id.get(body)
            if obj in self._static_ids and force > cfg.inoperable_contact_n:
                out.touched_inoperable.append(obj)
                out.valid, out.reason = False, f'touches inoperable object {obj}'
                out.blocked_by = obj
                return True
        if out.max_force_n > cfg.force_limit_n:
            worst = max(forces, key=forces.get) if forces else -1
            out.blocked_by = self._body_to_id.get(worst)
            out.valid = False
            out.reason = f'contact force {out.max_force_n:.1f} N over {cfg.force_limit_n} N'
            return True
        lag = float(np.linalg.norm(self._xy(self._probe) - target))
        out.max_tracking_error_m = max(out.max_tracking_error_m, lag)
        if lag > cfg.max_tracking_error_m:
            worst = max(forces, key=forces.get) if forces else None
            out.blocked_by = self._body_to_id.get(worst) if worst is not None else None
            out.valid, out.reason = False, f'probe blocked ({lag:.3f} m behind the path)'
            return True
        return False


def _resample(path: np.ndarray, spacing: float) -> np.ndarray:
    """Points along the polyline about ``spacing`` apart, ends included."""
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    if cum[-1] <= 0.0:
        return path[:1].copy()
    s = np.linspace(0.0, cum[-1], max(2, int(math.ceil(cum[-1] / spacing)) + 1))
    return np.stack([np.interp(s, cum, path[:, 0]), np.interp(s, cum, path[:, 1])], axis=1)
