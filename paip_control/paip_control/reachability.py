"""Where the end effector can go without the arm's body meeting the cabinet: a clearance map.

The planner moves the end effector as a point in the shelf plane, but the rest of the arm
follows: the impedance law's null-space posture term decides where the elbow goes, and with
the end effector near a side wall the elbow (lbr_iiwa_link_3, 0.3 to 0.7 m above the shelf and
about 12 cm thick) lies outside the workspace: measured with the controller in PyBullet, the
elbow touches the left wall once the end effector is left of x = 0.40 m at mid-depth, and every
catastrophic episode of the first experiment runs was this elbow pressing a side wall at 90 to
245 N. The skin cannot help early enough (the elbow has contact units, no proximity rays), so
the arm's body has to be kept off the walls in the plan.

Why the controller's posture can be computed without simulating it: the law is at rest when
the null-space part of K_n (q_home - q) vanishes, that is when q_home - q is orthogonal to the
self-motion directions null(J). That condition does not depend on the metric of the projector
(the dynamically consistent one of the law, or the Euclidean one used here), so a resolved-rate
solve with the same posture term, tool orientation (down, yaw, tilt) reaches the same joint state
the controller settles in (checked against the simulated controller in test_reachability).
The clearance of that posture to the cabinet's boxes, from PyBullet's closest points, is the
value of a cell; the planner forbids cells below its margin.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import pybullet

from paip_control.impedance import rotation_error, tool_rotation
from paip_control.kinematics import ArmModel

Box = tuple[Sequence[float], Sequence[float]]   # (centre xyz, half extents xyz), m
WALL_THICKNESS_M = 0.05    # only the inner faces matter; thick enough to have no far side

SOLVE_STEP_RAD = 1e-5      # the solve has converged when an iteration moves q less than this
SOLVE_ITERATIONS = 200
DLS_DAMPING = 0.02         # damped least squares: bounded steps near singular postures
POSTURE_GAIN = 0.5         # fraction of the null-space posture error taken per iteration


@dataclass(frozen=True)
class Posture:
    """The controller's rest posture for one end-effector position, and how good it is."""

    q: np.ndarray              # (n,) joint positions, rad
    position_error_m: float    # left over by the solve (large: out of reach)
    clearance_m: float         # smallest distance of any arm link to the cabinet (< 0: inside)


@dataclass(frozen=True)
class BodyProximity:
    """Where the arm's body comes nearest the cabinet."""

    distance_m: float          # signed: < 0 inside a box
    link: int                  # PyBullet link index on the arm
    point: np.ndarray          # (3,) the nearest point on the arm, world, m
    normal: np.ndarray         # (3,) unit, from the cabinet towards the arm


class ArmClearance:
    """Steady postures of the impedance controller and their distance to the cabinet.

    The cabinet's boxes are loaded into the arm model's private PyBullet client; the arm is
    only reset and queried there, never stepped, so the boxes never push it.
    """

    def __init__(self, model: ArmModel, q_home: Sequence[float], yaw_rad: float,
                 cabinet_boxes: Sequence[Box], query_distance_m: float = 0.5,
                 tilt_rad: float = 0.0) -> None:
        self.model = model
        self.q_home = np.asarray(q_home, dtype=float)
        self.rot_tool = tool_rotation(yaw_rad, tilt_rad)   # as the controller holds it
        self.query_distance_m = query_distance_m
        client = model.client
        self._boxes = []
        for centre, half in cabinet_boxes:
            shape = pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=list(half),
                                                  physicsClientId=client)
            self._boxes.append(pybullet.createMultiBody(0.0, shape, basePosition=list(centre),
                                                        physicsClientId=client))

    def solve(self, x_goal: Sequence[float], q_start: np.ndarray | None = None) -> np.ndarray:
        """The joint state the controller comes to rest in with its reference at x_goal."""
        goal = np.asarray(x_goal, dtype=float)
        q = (self.q_home if q_start is None else np.asarray(q_start, dtype=float)).copy()
        eye = np.eye(self.model.dof)
        for _ in range(SOLVE_ITERATIONS):
            x, rot = self.model.pose(q)
            err = np.concatenate([goal - x, rotation_error(self.rot_tool, rot)])
            jac = self.model.jacobian(q)
            pinv = jac.T @ np.linalg.inv(jac @ jac.T + DLS_DAMPING ** 2 * np.eye(6))
            null_step = (eye - pinv @ jac) @ (POSTURE_GAIN * (self.q_home - q))
            step = pinv @ err + null_step
            q_next = np.clip(q + step, self.model.lower, self.model.upper)
            moved = float(np.linalg.norm(q_next - q))
            q = q_next
            if moved < SOLVE_STEP_RAD:
                break
        return q

    def clearance(self, q: np.ndarray) -> float:
        """Smallest signed distance from any arm link to any cabinet box at q, m."""
        return self.closest(q)[0]

    def closest(self, q: np.ndarray) -> tuple[float, int]:
        """That distance and the arm link it belongs to (-1: nothing within the query)."""
        self.model.pose(q)
        nearest = self.closest_point(self.query_distance_m)
        return (self.query_distance_m, -1) if nearest is None else (nearest.distance_m,
                                                                     nearest.link)

    def closest_point(self, within_m: float) -> BodyProximity | None:
        """The arm's point nearest the cabinet at the joint state the model was last set to.

        None when no link is within ``within_m``. The caller sets the state (``model.pose`` or
        ``model.state``), so a control cycle that has just evaluated the model pays only for
        the distance query.
        """
        client, robot = self.model.client, self.model.robot
        best = None
        for box in self._boxes:
            for point in pybullet.getClosestPoints(robot, box, within_m, physicsClientId=client):
                if best is None or point[8] < best[8]:
                    best = point
        if best is None:
            return None
        # contactNormalOnB points from the box (B) towards the arm (A): away from the cabinet
        return BodyProximity(distance_m=float(best[8]), link=int(best[3]),
                             point=np.asarray(best[5], dtype=float),
                             normal=np.asarray(best[7], dtype=float))

    def body_shadow(self, x_goal: Sequence[float], height_m: float, step_m: float = 0.01,
                    reach_m: float = 0.15, q_start: np.ndarray | None = None) -> np.ndarray:
        """Where the arm's body stands below height_m, as offsets from the control point (m).

        The (k, 2) xy offsets of the step_m-wide vertical columns, from the shelf (z = 0) up to
        height_m, that any arm link enters at the controller's rest posture for x_goal. Why:
        the planner plans the control point with the wrist's disc (about 5.5 cm) around it,
        but at the height of the objects the links above the wrist stand out further: 8 to 10
        cm towards +x and the entrance at the iiwa's default tool yaw (lbr_iiwa_link_5 and
        _6), and it was those links, 18 to 21 cm up, that pressed the objects in the E3
        episodes recorded on 2026-12-24 (objects_6 seeds 14 and 16, objects_9 seed 16).
        """
        self.model.pose(self.solve(x_goal, q_start))
        client = self.model.client
        half = [step_m / 2.0, step_m / 2.0, height_m / 2.0]
        probe = pybullet.createMultiBody(
            0.0, pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half,
                                               physicsClientId=client),
            basePosition=[0.0, 0.0, -10.0], physicsClientId=client)
        try:
            offsets = np.arange(-reach_m, reach_m + 1e-9, step_m)
            inside = []
            for dx in offsets:
                for dy in offsets:
                    pybullet.resetBasePositionAndOrientation(
                        probe, [x_goal[0] + dx, x_goal[1] + dy, height_m / 2.0], [0, 0, 0, 1],
                        physicsClientId=client)
                    if pybullet.getClosestPoints(self.model.robot, probe, 0.0,
                                                 physicsClientId=client):
                        inside.append((dx, dy))
        finally:
            pybullet.removeBody(probe, physicsClientId=client)
        return np.asarray(inside, dtype=float).reshape(-1, 2)

    def posture(self, x_goal: Sequence[float], q_start: np.ndarray | None = None) -> Posture:
        """Solve, then measure what is left of the position error and the clearance."""
        q = self.solve(x_goal, q_start)
        x, _ = self.model.pose(q)
        return Posture(q=q, position_error_m=float(np.linalg.norm(np.asarray(x_goal) - x)),
                       clearance_m=self.clearance(q))

    def clearance_map(self, xs: np.ndarray, ys: np.ndarray, height_m: float) -> np.ndarray:
        """Clearance (m) at every (ys[i], xs[j]) of a grid at the end-effector height.

        Rows are y, columns x (the map's layout). A cell the solve cannot reach within 5 mm
        gets -1: out of reach counts as colliding. Each solve starts from its neighbour's
        posture, as the arm would arrive there, and finds the same local rest posture.
        """
        out = np.empty((len(ys), len(xs)))
        q_row = self.q_home
        for i, y in enumerate(ys):
            q = q_row
            for j, x in enumerate(xs):
                p = self.posture((float(x), float(y), height_m), q)
                out[i, j] = p.clearance_m if p.position_error_m < 0.005 else -1.0
                q = p.q
                if j == 0:
                    q_row = p.q
        return out


def cabinet_boxes(workspace_min_xy: Sequence[float], workspace_max_xy: Sequence[float],
                  interior_height_m: float) -> list[Box]:
    """Side walls, back panel and top of a cabinet whose interior is the workspace.

    The planners know the cabinet's frame but not its contents (the paper's setting): its
    inner faces are the workspace borders (the cost map's), the opening faces -y, and the
    shelf is left out because the controller holds the end effector at a fixed height above it.
    """
    (x0, y0), (x1, y1) = workspace_min_xy, workspace_max_xy
    t, h = WALL_THICKNESS_M, interior_height_m
    xc, xh = (x0 + x1) / 2.0, (x1 - x0) / 2.0 + 2.0 * t
    yc, yh = (y0 + y1) / 2.0, (y1 - y0) / 2.0 + t
    return [
        ((x0 - t / 2.0, yc, h / 2.0), (t / 2.0, yh, h / 2.0)),
        ((x1 + t / 2.0, yc, h / 2.0), (t / 2.0, yh, h / 2.0)),
        ((xc, y1 + t / 2.0, h / 2.0), (xh, t / 2.0, h / 2.0)),
        ((xc, yc, h + t / 2.0), (xh, yh, t / 2.0)),
    ]


def _sample_axis(lo: float, hi: float, step_m: float) -> np.ndarray:
    """Evenly spaced samples from lo to hi, both included, at most step_m apart."""
    return np.linspace(lo, hi, int(np.ceil((hi - lo) / step_m)) + 1)


def clearance_on_cells(arm: ArmClearance, workspace_min_xy: Sequence[float],
                       resolution_m: float, cells: tuple[int, int], height_m: float,
                       sample_step_m: float) -> np.ndarray:
    """The clearance map at the centres of a rows x cols grid (rows = y), in m.

    Solved every sample_step_m (2 cm: 784 solves, about a second here, where every cell of a
    100 x 100 map would take 15 s) and interpolated bilinearly onto the cell centres: the
    clearance changes smoothly with the end-effector position, and the planners forbid cells
    with a margin that covers the interpolation error.
    """
    rows, cols = cells
    x0, y0 = workspace_min_xy
    xc = x0 + (np.arange(cols) + 0.5) * resolution_m
    yc = y0 + (np.arange(rows) + 0.5) * resolution_m
    xs = _sample_axis(float(xc[0]), float(xc[-1]), sample_step_m)
    ys = _sample_axis(float(yc[0]), float(yc[-1]), sample_step_m)
    coarse = arm.clearance_map(xs, ys, height_m)
    along_x = np.array([np.interp(xc, xs, row) for row in coarse])        # len(ys) x cols
    return np.array([np.interp(yc, ys, column) for column in along_x.T]).T
