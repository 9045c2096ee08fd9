"""The simulated arm and cabinet without ROS: step physics, read the e-skin, keep the episode.

``SimBridge`` is what the node wraps, and what in-process users (the perception benchmark, the
closed-loop baselines) use directly: ``set_command`` a torque vector (checked), ``step``, read
``joint_state`` / ``ee_state`` / ``proximity`` / ``tactile`` / ``ground_truth`` / ``episode``.
Everything returned is numpy arrays and dataclasses.

Two PyBullet clients: the physics client (arm, cabinet, objects) and an environment-only client
for the proximity rays, whose movable objects are synced to the physics poses before each cast.
"""
from __future__ import annotations

import os
import time
from dataclasses import dataclass, field, replace

import numpy as np
import pybullet as pb

from paip_sim_bridge import world
from paip_sim_bridge.arm import (
    HOME_JOINT_POSITIONS,
    ROBOT_BASE_XYZ,
    Arm,
    CheckedCommand,
    EEState,
    check_command,
)
from paip_sim_bridge.episode import EpisodeConfig, EpisodeSnapshot, EpisodeTracker
from paip_sim_bridge.eskin import (
    ESkin,
    ProximityReading,
    TactileReading,
    build_layout,
    link_frames,
)
from paip_sim_bridge.scenario import Scenario


@dataclass(frozen=True)
class BridgeConfig:
    """Everything the bridge needs besides the scenario (the node's parameters)."""

    gui: bool = False
    physics_hz: float = 240.0
    solver_iterations: int = 50
    robot_base_xyz: tuple[float, float, float] = ROBOT_BASE_XYZ
    home_joint_positions: tuple[float, ...] = HOME_JOINT_POSITIONS
    joint_damping: float = 0.05
    ee_height_m: float = 0.10
    proximity_rays: int = 128
    proximity_range_m: float = 0.05
    proximity_min_range_m: float = 0.002
    tactile_noise_n: float = 0.0
    noise_seed: int = 0
    command_timeout_s: float = 0.05
    cabinet: world.CabinetGeometry = field(default_factory=world.CabinetGeometry)
    episode: EpisodeConfig = field(default_factory=EpisodeConfig)


@dataclass(frozen=True)
class JointState:
    """Joint names, positions, velocities and the torques applied in the last step."""

    names: list[str]
    position: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray


@dataclass(frozen=True)
class ObjectState:
    """Ground truth of one object."""

    id: int
    shape: str
    position: np.ndarray      # centre of mass, world
    orientation: np.ndarray   # quaternion x, y, z, w
    footprint: np.ndarray     # (N, 2) world, at the current pose
    theta: np.ndarray
    fixed: bool
    operable: bool
    operational_cost: float
    displacement_m: float     # planar distance from the rest position


@dataclass
class StepTimes:
    """Wall time of each part of the last step (s), for the benchmark."""

    physics: float = 0.0
    proximity: float = 0.0
    tactile: float = 0.0


class SimBridge:
    """Physics, e-skin and episode for one scenario at a time."""

    def __init__(self, config: BridgeConfig, scenario: Scenario):
        # PyBullet's GUI aborts the process without a display: fall back to DIRECT instead.
        self.gui_unavailable = config.gui and not os.environ.get('DISPLAY')
        if self.gui_unavailable:
            config = replace(config, gui=False)
        self.config = config
        self.dt = 1.0 / config.physics_hz
        self.client = pb.connect(pb.GUI if config.gui else pb.DIRECT)
        self.ray_client = pb.connect(pb.DIRECT)
        for c in (self.client, self.ray_client):
            pb.setPhysicsEngineParameter(fixedTimeStep=self.dt,
                                         numSolverIterations=config.solver_iterations,
                                         physicsClientId=c)
        pb.setGravity(0, 0, -world.GRAVITY_M_S2, physicsClientId=self.client)
        if config.gui:
            pb.configureDebugVisualizer(pb.COV_ENABLE_GUI, 0, physicsClientId=self.client)
            pb.resetDebugVisualizerCamera(1.2, 200.0, -35.0, [0.575, 0.3, 0.1],
                                          physicsClientId=self.client)
        self.arm = Arm(self.client, config.robot_base_xyz, config.joint_damping, config.gui)
        self.home = np.asarray(config.home_joint_positions, dtype=float)
        self.arm.reset(self.home)
        layout = build_layout(self.client, self.arm.body, self.arm.link_names,
                              config.proximity_rays)
        self.skin = ESkin(layout, config.proximity_range_m, config.proximity_min_range_m,
                          config.tactile_noise_n, config.noise_seed)
        self.bodies = world.build_world(self.client, Scenario(targets=[[0, 0, 0]]),
                                        config.cabinet, visual=config.gui)
        self.ray_bodies = world.build_world(self.ray_client, Scenario(targets=[[0, 0, 0]]),
                                            config.cabinet, dynamics=False)
        self.episode_tracker = EpisodeTracker(config.episode, np.zeros((1, 3)))
        self.sim_time_s = 0.0
        self.steps = 0
        self.times = StepTimes()
        self._contacts: list = []
        self._command: np.ndarray | None = None
        self._command_time_s = -np.inf
        self._hold_q: np.ndarray | None = None
        self.holding = True
        self.load_scenario(scenario)

    # ------------------------------------------------------------------ scenario

    def load_scenario(self, scenario: Scenario) -> None:
        """Replace the objects, put the arm home and start a new episode."""
        world.remove_objects(self.client, self.bodies)
        world.remove_objects(self.ray_client, self.ray_bodies)
        self.scenario = scenario
        for spec in scenario.objects:
            self.bodies.objects[spec.id] = world.create_object(
                self.client, spec, self.config.gui, dynamics=True)
            self.ray_bodies.objects[spec.id] = world.create_object(
                self.ray_client, spec, False, dynamics=False)
        self.specs = {s.id: s for s in scenario.objects}
        self.dynamics = world.ObjectDynamics(self.client, scenario.objects, self.bodies.objects)
        self._movable = [s.id for s in scenario.objects if not s.fixed]
        self._inoperable_movable = [s.id for s in scenario.objects
                                    if not s.fixed and not s.operable()]
        self.reset()

    def reset(self) -> None:
        """Objects back to rest, arm home, hold mode, new episode (sim time keeps running)."""
        for spec in self.scenario.objects:
            position, orientation = world.rest_pose(spec)
            for client, bodies in ((self.client, self.bodies), (self.ray_client, self.ray_bodies)):
                body = bodies.objects[spec.id]
                pb.resetBasePositionAndOrientation(body, position, orientation,
                                                   physicsClientId=client)
                pb.resetBaseVelocity(body, [0, 0, 0], [0, 0, 0], physicsClientId=client)
        self.arm.reset(self.home)
        self._contacts = []
        self._command = None
        self._command_time_s = -np.inf
        self._hold_q = self.home.copy()
        self.holding = True
        self.episode_tracker.restart(np.asarray(self.scenario.targets),
                                     self.scenario.seed, self.sim_time_s)

    # ------------------------------------------------------------------ command and step

    def set_command(self, torques: np.ndarray | list[float]) -> CheckedCommand:
        """Check an effort command; a valid (or clamped) one is applied from the next step on."""
        checked = check_command(torques, self.arm.effort_limits)
        if checked.torques is not None:
            self._command = checked.torques
            self._command_time_s = self.sim_time_s
        return checked

    def command_is_fresh(self) -> bool:
        """A valid command arrived within command_timeout_s of sim time."""
        return self.sim_time_s - self._command_time_s <= self.config.command_timeout_s

    def step(self) -> None:
        """One physics step: the command (or the safe hold), object dynamics, bookkeeping."""
        start = time.perf_counter()
        if self.command_is_fresh() and self._command is not None:
            self.holding = False
            self._hold_q = None
            tau = self._command
        else:
            if self._hold_q is None:
                self._hold_q = self.arm.joint_state()[0]
            self.holding = True
            tau = self.arm.hold_torques(self._hold_q)
        self.arm.apply_torques(tau)
        self.dynamics.apply()
        pb.stepSimulation(physicsClientId=self.client)
        self.sim_time_s = (self.steps + 1) * self.dt
        self.steps += 1
        self._contacts = pb.getContactPoints(bodyA=self.arm.body, physicsClientId=self.client)
        max_force = max((c[9] for c in self._contacts), default=0.0)
        ee = self.arm.ee_state().position
        self.episode_tracker.update(self.sim_time_s, ee, max_force,
                                    self._displacements(self._inoperable_movable))
        self.times.physics = time.perf_counter() - start

    def strongest_contact(self) -> str:
        """The strongest contact on the arm in the last step, in words (for event logs)."""
        if not self._contacts:
            return 'no contact'
        c = max(self._contacts, key=lambda c: c[9])
        names = {v: k for k, v in self.bodies.cabinet.items()}
        names.update({v: f'object {k}' for k, v in self.bodies.objects.items()})
        link = self.arm.link_names[c[3]] if 0 <= c[3] < len(self.arm.link_names) else c[3]
        return (f'{c[9]:.1f} N between link {link} and {names.get(c[2], c[2])} at '
                f'({c[5][0]:.3f}, {c[5][1]:.3f}, {c[5][2]:.3f})')

    def hold(self) -> None:
        """Drop the current command: the next steps hold the arm where it is."""
        self._command = None
        self._command_time_s = -np.inf

    def _displacements(self, ids: list[int]) -> np.ndarray:
        """Planar distance of each object from its rest position."""
        out = np.empty(len(ids))
        for i, oid in enumerate(ids):
            position, _ = pb.getBasePositionAndOrientation(self.bodies.objects[oid],
                                                           physicsClientId=self.client)
            out[i] = np.hypot(position[0] - self.specs[oid].xy[0],
                              position[1] - self.specs[oid].xy[1])
        return out

    # ------------------------------------------------------------------ readings

    def joint_state(self) -> JointState:
        """Joint state in URDF order."""
        q, dq = self.arm.joint_state()
        return JointState(self.arm.joint_names, q, dq, self.arm.applied.copy())

    def ee_state(self) -> EEState:
        """Pose and twist of the control point."""
        return self.arm.ee_state()

    def _frames(self) -> dict[int, tuple]:
        return link_frames(self.client, self.arm.body, self.skin.links)

    def sync_ray_world(self) -> None:
        """Copy the movable objects' poses into the ray client."""
        for oid in self._movable:
            position, orientation = pb.getBasePositionAndOrientation(
                self.bodies.objects[oid], physicsClientId=self.client)
            pb.resetBasePositionAndOrientation(self.ray_bodies.objects[oid], position,
                                               orientation, physicsClientId=self.ray_client)

    def proximity(self) -> ProximityReading:
        """Cast every proximity ray now."""
        start = time.perf_counter()
        self.sync_ray_world()
        reading = self.skin.cast(self.ray_client, self._frames())
        self.times.proximity = time.perf_counter() - start
        return reading

    def tactile(self) -> TactileReading:
        """Contact readings of every skin unit now (from the last step's contacts)."""
        start = time.perf_counter()
        reading = self.skin.tactile(self.client, self.arm.body, self._frames(), self._contacts)
        self.times.tactile = time.perf_counter() - start
        return reading

    def ground_truth(self) -> list[ObjectState]:
        """True pose, footprint and theta of every object."""
        out = []
        for spec in self.scenario.objects:
            position, orientation = pb.getBasePositionAndOrientation(
                self.bodies.objects[spec.id], physicsClientId=self.client)
            position = np.asarray(position)
            footprint = spec.footprint(position[:2], world.yaw_of(orientation))
            out.append(ObjectState(
                spec.id, spec.shape, position, np.asarray(orientation), footprint,
                np.asarray(spec.theta, dtype=float), spec.fixed, spec.operable(),
                spec.operational_cost(),
                float(np.hypot(position[0] - spec.xy[0], position[1] - spec.xy[1]))))
        return out

    def episode(self) -> EpisodeSnapshot:
        """Episode bookkeeping now."""
        return self.episode_tracker.snapshot()

    def object_poses(self) -> dict[int, tuple[np.ndarray, np.ndarray]]:
        """Current pose of every object (to copy the scene into another simulator)."""
        return {oid: tuple(np.asarray(v) for v in pb.getBasePositionAndOrientation(
            body, physicsClientId=self.client)) for oid, body in self.bodies.objects.items()}

    def close(self) -> None:
        """Disconnect both clients."""
        for c in (self.client, self.ray_client):
            if pb.isConnected(c):
                pb.disconnect(c)
