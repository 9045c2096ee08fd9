"""Simulation-based baseline (paper ref. [13]): random B-spline candidates checked by rollouts.

Each planning call loads the perceived scene into the private PyBullet client once, then rolls
out candidates in a fixed order: the last chosen path (re-anchored at the current end effector,
so the plan stays steady between calls), the straight line, then random B-splines through via
points around it. A candidate is admissible when its rollout reaches the goal without exceeding
the force limit, without touching an inoperable object and without the probe being stopped;
the admissible candidate of least J = length + push_weight * (sum of object displacements) wins.
Rolling out is the expensive part, so candidates stop at ``time_budget_s`` (the node gives it
in sim time, scaled to the wall clock by the measured sim-to-wall rate, so that a loaded
machine does not roll out fewer candidates per sim second).

Like the model-based planner (and as the paper reports for both baselines), it refuses a goal
that lies inside a perceived object when ``fail_if_goal_occupied`` is set: it plans motions
through the scene, not the perception of the object that hides the target.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from paip_bringup.baselines import bspline
from paip_bringup.baselines.rollout import (
    PerceivedObject,
    RolloutConfig,
    RolloutOutcome,
    RolloutWorld,
)
from paip_perception.geometry import convex_hull
from paip_sim_bridge.scenario import point_in_convex


@dataclass(frozen=True)
class SimPlannerConfig:
    """Candidate generation and selection (m, s)."""

    candidate_count: int = 8
    via_count: int = 2
    lateral_spread_m: float = 0.08
    path_spacing_m: float = 0.01
    push_weight: float = 5.0
    time_budget_s: float = 1.5
    fail_if_goal_occupied: bool = True
    reuse_last_path: bool = True
    rollout: RolloutConfig = field(default_factory=RolloutConfig)


@dataclass
class SimPlanResult:
    """One planning call; ``path`` (world, m) is the chosen spline as a polyline."""

    success: bool
    path: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    reason: str = ''
    outcome: RolloutOutcome | None = None
    outcomes: list[RolloutOutcome] = field(default_factory=list)
    cost: float = float('inf')
    solve_time_s: float = 0.0


def goal_occupant(goal: np.ndarray, objects: list[PerceivedObject]) -> int | None:
    """Id of the perceived object whose footprint contains the goal, or None."""
    for obj in objects:
        hull = convex_hull(np.asarray(obj.footprint, dtype=float).reshape(-1, 2))
        if len(hull) >= 3 and point_in_convex(goal, hull):
            return int(obj.id)
    return None


class SimulationPlanner:
    """Plans by rolling random candidates out in a private copy of the perceived scene."""

    def __init__(self, cfg: SimPlannerConfig | None = None, seed: int = 0):
        self.cfg = cfg or SimPlannerConfig()
        self.rng = np.random.default_rng(seed)
        self.world = RolloutWorld(self.cfg.rollout)
        self._last_control: np.ndarray | None = None
        self._last_goal: np.ndarray | None = None

    def close(self) -> None:
        """Release the private PyBullet client."""
        self.world.close()

    def reset(self) -> None:
        """Forget the last chosen path (a new goal or episode)."""
        self._last_control = None
        self._last_goal = None

    def plan(self, start_xy, goal_xy, objects: list[PerceivedObject],
             time_budget_s: float | None = None) -> SimPlanResult:
        """Plan start -> goal (world, m) through the perceived scene.

        ``time_budget_s`` (wall clock) replaces the configured one for this call: the node
        passes its sim-time budget at the measured sim-to-wall rate.
        """
        t0 = time.perf_counter()
        budget_s = self.cfg.time_budget_s if time_budget_s is None else time_budget_s
        result = self._plan(np.asarray(start_xy, float).reshape(2),
                            np.asarray(goal_xy, float).reshape(2), objects, t0, budget_s)
        result.solve_time_s = time.perf_counter() - t0
        return result

    def _plan(self, start: np.ndarray, goal: np.ndarray, objects: list[PerceivedObject],
              t0: float, budget_s: float) -> SimPlanResult:
        cfg = self.cfg
        lo = np.asarray(cfg.rollout.workspace_min_xy, dtype=float)
        hi = np.asarray(cfg.rollout.workspace_max_xy, dtype=float)
        if not np.all(np.isfinite(start)):
            return SimPlanResult(False, reason='start not finite')
        if not (np.all(np.isfinite(goal)) and np.all(goal >= lo) and np.all(goal <= hi)):
            return SimPlanResult(False, reason='goal outside the workspace')
        occupant = goal_occupant(goal, objects)
        if cfg.fail_if_goal_occupied and occupant is not None:
            return SimPlanResult(False, reason=f'goal inside perceived object {occupant}: '
                                 'the simulation-based planner finds no feasible path')
        if self._last_goal is not None and not np.allclose(self._last_goal, goal, atol=1e-6):
            self.reset()
        self.world.load(objects, start)
        best = SimPlanResult(False, reason='no candidate was admissible')
        for control in self._candidates(start, goal, lo, hi):
            if best.outcomes and time.perf_counter() - t0 > budget_s:
                break
            path = bspline.sample_polyline(control, cfg.path_spacing_m)
            outcome = self.world.rollout(path)
            best.outcomes.append(outcome)
            if not outcome.valid:
                continue
            length = float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)))
            cost = length + cfg.push_weight * outcome.total_push_m
            if cost < best.cost:
                best.success, best.path, best.cost = True, path, cost
                best.outcome, best.reason = outcome, ''
                self._last_control, self._last_goal = control, goal.copy()
        if not best.success:
            reasons = sorted({o.reason.split(' (')[0] for o in best.outcomes})
            best.reason = f'{len(best.outcomes)} candidates rejected: {"; ".join(reasons)}'
        return best

    def _candidates(self, start: np.ndarray, goal: np.ndarray, lo: np.ndarray,
                    hi: np.ndarray) -> list[np.ndarray]:
        """Last chosen path re-anchored at the start (if any), straight line, random splines."""
        cfg = self.cfg
        out = bspline.random_candidates(self.rng, start, goal, cfg.candidate_count,
                                        cfg.via_count, cfg.lateral_spread_m, lo, hi)
        if cfg.reuse_last_path and self._last_control is not None:
            out.insert(0, reanchor(self._last_control, start, goal))
        return out


def reanchor(control: np.ndarray, start: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """The last chosen control polygon, re-anchored at the new start.

    Via points already passed (no nearer the goal than the start is) are dropped, so the arm
    never turns back for them.
    """
    ahead = np.linalg.norm(start - goal)
    vias = [v for v in control[1:-1] if np.linalg.norm(v - goal) < ahead]
    return np.vstack([start, *vias, goal])
