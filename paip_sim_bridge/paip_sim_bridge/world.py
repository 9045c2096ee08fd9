"""Build a scenario into a PyBullet client: the cabinet, the objects and their true theta.

Used twice by the bridge: once in the physics client (with the arm) and once in an
environment-only client that serves the proximity ray casts (casting in the client that holds
the arm's meshes is 20 times slower, see shared/notes/ompl-pybullet-torch.md).

Object physics (true theta by construction): every physics step each movable object gets the
planar external force -k (p - p_rest) - c v at its centre of mass, and its friction coefficient
is mu = f / (m g) against a shelf of friction 1 (Bullet multiplies the two), so that pushing it
takes F = k dx + c v + f sign(v). Fixed objects are static bodies (mass 0).

Collision margins of the shelf and of movable objects are 0: with Bullet's default margins a
cylinder (or a convex mesh) pushed at the arm's height (0.1 m) below its friction slid 5 mm at
5 N and 14 mm at 24 N (its shelf contacts sat inside the footprint, so the push's tipping moment
rocked it across them), which made an inoperable object "displaced" by any touch; with margin 0
it holds (0.1 mm at 24 N, test_bridge_core).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pybullet as pb

from paip_sim_bridge.scenario import GRAVITY_M_S2, ObjectSpec, Scenario

SHELF_FRICTION = 1.0
UPRIGHT_INERTIA_KG_M2 = 1.0e4
# Rotational spring-damper about the world x and y axes that keeps movable objects upright. The
# huge inertia alone only slows tipping: an arm pressing a tall object at 0.1 m with more than
# m g r / h (the water bottle of Fig. 8: 8 N) tilts it steadily, and after ~10 s at 23 N the
# tilted bottle's base lost its grip and it slid 9 mm (an "inoperable object displaced" event).
# K: 6 N m of tipping moment tilts 0.6 mrad; D critically damps I = 1e4 (2 sqrt(K I)).
UPRIGHT_STIFFNESS_NM_RAD = 1.0e4
SHELF_COLLISION_MARGIN_M: float | None = 0.0     # None: Bullet's default
OBJECT_COLLISION_MARGIN_M: float | None = 0.0
UPRIGHT_DAMPING_NMS_RAD = 2.0e4
WALL_FRICTION = 0.2
COLORS = {'fixed': (0.35, 0.35, 0.38, 1.0), 'operable': (0.25, 0.65, 0.35, 1.0),
          'inoperable': (0.80, 0.30, 0.25, 1.0), 'cabinet': (0.75, 0.65, 0.50, 1.0)}


@dataclass(frozen=True)
class CabinetGeometry:
    """The cabinet around the workspace (m). Shelf top is z = 0, the opening faces -y."""

    workspace_min_xy: tuple[float, float] = (0.30, 0.05)
    workspace_max_xy: tuple[float, float] = (0.85, 0.60)
    wall_thickness_m: float = 0.02
    interior_height_m: float = 0.75
    shelf_front_y_m: float = 0.0

    def boxes(self) -> list[tuple[str, tuple[float, float, float], tuple[float, float, float]]]:
        """(name, centre, half extents) of the shelf, the side walls, the back and the top."""
        (x0, _), (x1, y1) = self.workspace_min_xy, self.workspace_max_xy
        t, h, yf = self.wall_thickness_m, self.interior_height_m, self.shelf_front_y_m
        xc, xh = (x0 + x1) / 2.0, (x1 - x0) / 2.0 + t
        yc, yh = (yf + y1 + t) / 2.0, (y1 + t - yf) / 2.0
        return [
            ('shelf', (xc, yc, -t / 2.0), (xh, yh, t / 2.0)),
            ('left_wall', (x0 - t / 2.0, yc, h / 2.0), (t / 2.0, yh, h / 2.0)),
            ('right_wall', (x1 + t / 2.0, yc, h / 2.0), (t / 2.0, yh, h / 2.0)),
            ('back_panel', (xc, y1 + t / 2.0, h / 2.0), (xh, t / 2.0, h / 2.0)),
            ('top', (xc, yc, h + t / 2.0), (xh, yh, t / 2.0)),
        ]


@dataclass
class WorldBodies:
    """Body ids of what ``build_world`` created in one client."""

    cabinet: dict[str, int] = field(default_factory=dict)
    objects: dict[int, int] = field(default_factory=dict)


def create_cabinet(client: int, geometry: CabinetGeometry, visual: bool) -> dict[str, int]:
    """Static boxes for the shelf, walls, back panel and top."""
    bodies = {}
    for name, centre, half in geometry.boxes():
        col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=client)
        vis = -1
        if visual:
            color = COLORS['cabinet'] if name != 'top' else (0.75, 0.65, 0.5, 0.25)
            vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=half, rgbaColor=color,
                                       physicsClientId=client)
        body = pb.createMultiBody(0.0, col, vis, basePosition=centre, physicsClientId=client)
        friction = SHELF_FRICTION if name == 'shelf' else WALL_FRICTION
        pb.changeDynamics(body, -1, lateralFriction=friction, physicsClientId=client)
        if name == 'shelf' and SHELF_COLLISION_MARGIN_M is not None:
            pb.changeDynamics(body, -1, collisionMargin=SHELF_COLLISION_MARGIN_M,
                              physicsClientId=client)
        bodies[name] = body
    return bodies


def _collision_shape(client: int, spec: ObjectSpec) -> int:
    """Collision shape of the object, centred at half its height."""
    h = spec.height_m
    if spec.shape == 'box':
        half = [spec.dims[0] / 2.0, spec.dims[1] / 2.0, h / 2.0]
        return pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=client)
    if spec.shape == 'cylinder':
        return pb.createCollisionShape(pb.GEOM_CYLINDER, radius=spec.dims[0], height=h,
                                       physicsClientId=client)
    if spec.shape == 'bottle':
        r = spec.dims[0]
        return pb.createCollisionShapeArray(
            [pb.GEOM_CYLINDER, pb.GEOM_CYLINDER], radii=[r, 0.4 * r], lengths=[0.7 * h, 0.3 * h],
            collisionFramePositions=[[0, 0, -0.15 * h], [0, 0, 0.35 * h]],
            physicsClientId=client)
    poly = np.asarray(spec.vertices, dtype=float)
    verts = [[x, y, z] for z in (-h / 2.0, h / 2.0) for x, y in poly]
    return pb.createCollisionShape(pb.GEOM_MESH, vertices=verts, physicsClientId=client)


def _visual_shape(client: int, spec: ObjectSpec) -> int:
    """Visual shape for the GUI, coloured by fixed / operable / inoperable."""
    color = COLORS['fixed' if spec.fixed else 'operable' if spec.operable() else 'inoperable']
    h = spec.height_m
    if spec.shape == 'box':
        half = [spec.dims[0] / 2.0, spec.dims[1] / 2.0, h / 2.0]
        return pb.createVisualShape(pb.GEOM_BOX, halfExtents=half, rgbaColor=color,
                                    physicsClientId=client)
    if spec.shape in ('cylinder', 'bottle'):
        return pb.createVisualShape(pb.GEOM_CYLINDER, radius=spec.dims[0], length=h,
                                    rgbaColor=color, physicsClientId=client)
    poly = np.asarray(spec.vertices, dtype=float)
    verts = [[x, y, z] for z in (-h / 2.0, h / 2.0) for x, y in poly]
    return pb.createVisualShape(pb.GEOM_MESH, vertices=verts, rgbaColor=color,
                                physicsClientId=client)


def friction_coefficient(spec: ObjectSpec) -> float:
    """The friction coefficient mu with mu m g = f against the shelf (friction 1)."""
    return spec.theta[2] / (spec.mass_kg * GRAVITY_M_S2 * SHELF_FRICTION)


def rest_pose(spec: ObjectSpec) -> tuple[list[float], list[float]]:
    """Position (centre of mass) and orientation of the object at rest on the shelf."""
    position = [spec.xy[0], spec.xy[1], spec.height_m / 2.0]
    return position, list(pb.getQuaternionFromEuler([0.0, 0.0, spec.yaw]))


def _upright_inertia(spec: ObjectSpec) -> list[float]:
    """Inertia that keeps the object upright: huge about x and y, a solid's about z.

    The paper's objects move in the shelf plane; a tall box pushed at 0.1 m height would
    otherwise tip over before it slides (its friction force exceeds m g w / 2h).
    """
    footprint = spec.local_footprint()
    izz = spec.mass_kg * float(np.mean(np.sum(footprint ** 2, axis=1))) / 2.0
    return [UPRIGHT_INERTIA_KG_M2, UPRIGHT_INERTIA_KG_M2, max(izz, 1e-5)]


def create_object(client: int, spec: ObjectSpec, visual: bool, dynamics: bool) -> int:
    """One object body; ``dynamics`` sets mass, friction and soft contact (physics client)."""
    col = _collision_shape(client, spec)
    vis = _visual_shape(client, spec) if visual else -1
    position, orientation = rest_pose(spec)
    mass = 0.0 if spec.fixed or not dynamics else spec.mass_kg
    body = pb.createMultiBody(mass, col, vis, basePosition=position,
                              baseOrientation=orientation, physicsClientId=client)
    if dynamics:
        friction = 1.0 if spec.fixed else friction_coefficient(spec)
        if not spec.fixed:
            pb.changeDynamics(body, -1, localInertiaDiagonal=_upright_inertia(spec),
                              physicsClientId=client)
            if OBJECT_COLLISION_MARGIN_M is not None:
                pb.changeDynamics(body, -1, collisionMargin=OBJECT_COLLISION_MARGIN_M,
                                  physicsClientId=client)
        pb.changeDynamics(body, -1, lateralFriction=friction, spinningFriction=0.0,
                          rollingFriction=0.0, linearDamping=0.0, angularDamping=0.05,
                          contactStiffness=spec.contact_stiffness,
                          contactDamping=spec.contact_damping, physicsClientId=client)
    return body


def build_world(client: int, scenario: Scenario, geometry: CabinetGeometry,
                visual: bool = False, dynamics: bool = True) -> WorldBodies:
    """Cabinet and objects of the scenario in the client."""
    bodies = WorldBodies(cabinet=create_cabinet(client, geometry, visual))
    for spec in scenario.objects:
        bodies.objects[spec.id] = create_object(client, spec, visual, dynamics)
    return bodies


def remove_objects(client: int, bodies: WorldBodies) -> None:
    """Remove the scenario's objects (the cabinet stays)."""
    for body in bodies.objects.values():
        pb.removeBody(body, physicsClientId=client)
    bodies.objects.clear()


class ObjectDynamics:
    """The planar spring-damper that gives each movable object its k and c (applied every step)."""

    def __init__(self, client: int, specs: list[ObjectSpec], bodies: dict[int, int]):
        self.client = client
        movable = [s for s in specs if not s.fixed]
        self.bodies = [bodies[s.id] for s in movable]
        self.rest_xy = np.array([s.xy for s in movable], dtype=float).reshape(-1, 2)
        self.k = np.array([s.theta[0] for s in movable], dtype=float)
        self.c = np.array([s.theta[1] for s in movable], dtype=float)

    def apply(self) -> None:
        """Apply -k (p - p_rest) - c v at each movable object's centre, and the upright torque."""
        for i, body in enumerate(self.bodies):
            position, orientation = pb.getBasePositionAndOrientation(
                body, physicsClientId=self.client)
            velocity, angular = pb.getBaseVelocity(body, physicsClientId=self.client)
            fx = -self.k[i] * (position[0] - self.rest_xy[i, 0]) - self.c[i] * velocity[0]
            fy = -self.k[i] * (position[1] - self.rest_xy[i, 1]) - self.c[i] * velocity[1]
            pb.applyExternalForce(body, -1, [fx, fy, 0.0], position, pb.WORLD_FRAME,
                                  physicsClientId=self.client)
            pb.applyExternalTorque(body, -1, upright_torque(orientation, angular),
                                   pb.WORLD_FRAME, physicsClientId=self.client)


def upright_torque(orientation: tuple[float, float, float, float],
                   angular_velocity: tuple[float, float, float]) -> list[float]:
    """World torque K (z_body x z_world) - D (wx, wy, 0): tilts the object back upright."""
    x, y, z, w = orientation
    z_body = (2.0 * (x * z + w * y), 2.0 * (y * z - w * x), 1.0 - 2.0 * (x * x + y * y))
    # z_body x (0, 0, 1) = (z_body_y, -z_body_x, 0)
    return [UPRIGHT_STIFFNESS_NM_RAD * z_body[1] - UPRIGHT_DAMPING_NMS_RAD * angular_velocity[0],
            -UPRIGHT_STIFFNESS_NM_RAD * z_body[0] - UPRIGHT_DAMPING_NMS_RAD * angular_velocity[1],
            0.0]


def yaw_of(orientation: tuple[float, float, float, float]) -> float:
    """Rotation about z of a quaternion (x, y, z, w)."""
    x, y, z, w = orientation
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
