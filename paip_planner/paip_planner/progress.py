"""Progress checking and no-go marks: what to do when the arm stops moving along a clear path.

The planner plans the end effector as a point; the arm around it can still be held (the wrist
wedged between two inoperable objects, the forearm on a box jammed against a wall) while the
point path stays clear, and then the loop presses on for the rest of the episode (the Fig. 8
cabinet: 100 s at 10 N in the gap between the water bottle and the jammed plastic bottle).
Nav2's answer is a progress checker (SimpleProgressChecker: move required_movement_radius
within movement_time_allowance) whose failure triggers a recovery; here the recovery is
planning-level: the stretch of the path just ahead of the arm, where it is held, is marked
no-go (cost 1 in the planner's copy of the map), so the planner looks for another way, and the
unreachable verdict follows when there is none. Marks belong to one task target.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from paip_planner.planning_core import path_remainder
from paip_planner.push_direction import unit


@dataclass
class ProgressChecker:
    """Fails when the arm has not moved required_movement_m within time_allowance_s."""

    required_movement_m: float = 0.02
    time_allowance_s: float = 8.0
    _anchor: np.ndarray | None = None
    _since_s: float = 0.0

    def reset(self) -> None:
        """Start over (a new target or a new mode)."""
        self._anchor = None

    def check(self, xy: np.ndarray, now_s: float) -> bool:
        """True while progressing; False once stuck (and the clock restarts from here)."""
        if self._anchor is None or np.linalg.norm(xy - self._anchor) >= self.required_movement_m:
            self._anchor, self._since_s = np.asarray(xy, dtype=float).copy(), now_s
            return True
        if now_s - self._since_s < self.time_allowance_s:
            return True
        self._anchor, self._since_s = np.asarray(xy, dtype=float).copy(), now_s
        return False


def point_ahead(path: np.ndarray, start: np.ndarray, distance: float) -> np.ndarray:
    """The point ``distance`` along the polyline from start's projection onto it."""
    rest, _ = path_remainder(path, start)
    lengths = np.linalg.norm(np.diff(rest, axis=0), axis=1)
    for a, b, length in zip(rest[:-1], rest[1:], lengths):
        if distance <= length:
            return a + (b - a) * (distance / max(length, 1e-18))
        distance -= length
    return rest[-1].copy()


@dataclass
class NoGoMarks:
    """Discs (cell coordinates) the planner must not cross, laid where the arm got held."""

    radius_cells: float
    centres: list = field(default_factory=list)
    version: int = 0

    def add(self, centre_cells: np.ndarray) -> None:
        """Mark one more disc."""
        self.centres.append(np.asarray(centre_cells, dtype=float).copy())
        self.version += 1

    def covers(self, centre_cells: np.ndarray, point_cells: np.ndarray) -> bool:
        """Whether a mark at centre_cells would reach the cell of point_cells (one cell spare)."""
        gap = np.asarray(point_cells, dtype=float) - np.asarray(centre_cells, dtype=float)
        return bool(np.linalg.norm(gap) <= self.radius_cells + 1.0)

    def clear(self) -> None:
        """Forget every mark (a new task target)."""
        if self.centres:
            self.centres = []
            self.version += 1

    def apply(self, cost: np.ndarray) -> np.ndarray:
        """The cost grid with every marked disc set to 1 (a copy when there are marks)."""
        if not self.centres:
            return cost
        h, w = cost.shape
        cols, rows = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
        out = cost.copy()
        for c in self.centres:
            out[(cols - c[0]) ** 2 + (rows - c[1]) ** 2 <= self.radius_cells ** 2] = 1.0
        return out


@dataclass
class SideStep:
    """Held beside the task target: head for a point to one side of it, then for it again.

    Why: held there, the wrist presses the object between it and the target straight into what
    jams it (the back wall, a neighbour) and the loop presses on until the budget ends: in E3
    seeds 0 to 11 on 9cccb4d, 6 of the 7 time-outs, 0.9 to 2.9 cm short, pressing at 13 to
    15 N for the last 30 s (objects_14 and objects_15 seed 5, 2026-12-25: the wrist's
    lbr_iiwa_link_7 on one object, normal along the push, for 30 s). A step to the side turns
    the push: the wrist slides along the held face, presses the object off its centre and
    comes at the target again from that side, so the object is pushed along another direction
    or turned (Nav2's recoveries after a failed progress check are the model: a short motion
    of another kind, then the task again). Sides alternate, the first the one the map shows
    freer; at most ``max_steps`` per task target, then the arm presses on as before.
    Off in the planner by default (its ``side_steps`` 0): measured, it solved about as many of
    the held episodes as pressing on does (docs/results/e3_side_step_df79364).
    """

    offset_m: float = 0.04        # the side point's distance from the target, square to the push
    duration_s: float = 3.0       # sim s the side point is headed for before the target again
    max_steps: int = 4            # side steps per task target (0: off)
    tolerance_m: float = 0.01     # the side point counts as reached within this
    goal: np.ndarray | None = None
    steps: int = 0
    _since_s: float = 0.0
    _side: float = 0.0            # +1 / -1: the side of the last step (0: none yet)

    def reset(self) -> None:
        """A new task target: no step taken yet."""
        self.goal, self.steps, self._side = None, 0, 0.0

    def start(self, ee: np.ndarray, task: np.ndarray, now_s: float,
              freer=None, allowed=None) -> np.ndarray | None:
        """Begin a step; its side point, or None when none is left (or no push is known).

        ``freer(a, b) -> bool``: whether side point a lies freer than b on the map (None: the
        left of the push first). ``allowed(point) -> bool``: whether the planner may go there
        (None: anywhere); a side it may not is passed over for the other.
        """
        push = unit(np.asarray(task, dtype=float) - np.asarray(ee, dtype=float))
        if self.steps >= self.max_steps or self.offset_m <= 0.0 or push is None:
            return None
        square = np.array([-push[1], push[0]])
        points = {1.0: task + self.offset_m * square, -1.0: task - self.offset_m * square}
        if self._side == 0.0:
            side = -1.0 if freer is not None and freer(points[-1.0], points[1.0]) else 1.0
        else:
            side = -self._side
        if allowed is not None and not allowed(points[side]):
            side = -side
            if not allowed(points[side]):
                return None
        self._side, self.steps, self._since_s = side, self.steps + 1, now_s
        self.goal = points[side]
        return self.goal.copy()

    def active(self, ee: np.ndarray, now_s: float) -> bool:
        """Whether the step is still on (its point neither reached nor its time up)."""
        if self.goal is None:
            return False
        if (now_s - self._since_s >= self.duration_s
                or float(np.linalg.norm(np.asarray(ee) - self.goal)) <= self.tolerance_m):
            self.goal = None
        return self.goal is not None
