"""``paip target-clearance``: which generated cabinets a straight push cannot clear for the wrist.

The arm reaches a target with the control point inside its wrist (about 5.3 cm in radius at the
control point's height, more where the objects are touched), so every object within that radius
of a target has to move out of the way, and the loop pushes it the way the arm comes, from the
entrance towards the back wall (+y). This classifies each target of each cabinet of an experiment
by the true scenario (no robot, no ROS), worst object first:
- ``wall``: an object near the target meets a wall before it clears the target, even alone in
  the cabinet: only a sideways push (or none) can make room;
- ``neighbour``: an object near it meets another object first (movable, so a chain may go);
- ``back``: every object near it clears the target pushed straight back;
- ``free``: no object within the wrist's radius of the target.
For the ``wall`` and ``neighbour`` cabinets it also says whether some push of one object at a
time clears the target: a push from the entrance side (the directions of
``PushGeometry.directions`` from sideways to straight back, none towards the entrance, which
would need the arm behind the object), the walls and the other objects where they stand, and
the arm assumed able to reach the object's far side (so it is a bound). Where none does, at
least two objects have to move together, or one has to be pulled. With ``--two-pushes`` it
also says whether one push of some object first (a neighbour moved aside, or the host itself
part of the way) leaves single pushes that clear: a bound on what a plan of two pushes could
win. It then says the same with the arm's reach: the push must also start from a staging
point the arm can stand at (the interactive planner's arm reach layer, built from the graph's
parameters; the point where the planner stages a clearing push,
``MotionIntention._decide_push``). A cabinet that clears
only with the arm's reach ignored needs a push from where this arm's body would meet the
cabinet (E3 10 s6 and 13 s6: the box at the back-left clears pushed to the right, from a wrist
standing by the left wall). With results
(``episodes.jsonl`` of ``paip experiment``), it counts successes per class, which is how the
README's E3 analysis was made.
Why: the loop's failures concentrate in one geometric class, and a user comparing planners
should know how many of their cabinets belong to it.
"""
from __future__ import annotations

import argparse
import pathlib
import sys
from collections import defaultdict
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from paip_bringup.compare import episode_lines
from paip_bringup.experiments import conditions
from paip_control.arm_params import arm_clearance_from_params, workspace_from_params
from paip_planner.grid_geometry import arm_reach_floor
from paip_planner.polygons import polyline_polygon_distance
from paip_planner.push_direction import (ROOM_TOLERANCE_M, PushGeometry, clear_shift,
                                         room_along, staging_point)
from paip_sim_bridge.scenario import (DEFAULT_TARGET_PLACEMENT, TARGET_PLACEMENTS,
                                      GeneratorConfig, Scenario, generate)

CLASSES = ('wall', 'neighbour', 'back', 'free')   # worst first
BACK = np.array([0.0, 1.0])                         # from the entrance towards the back wall
MAX_PUSH_M = 0.3


def _geometry(scenario: Scenario) -> PushGeometry:
    return PushGeometry(np.asarray(scenario.workspace_min_xy, dtype=float),
                        np.asarray(scenario.workspace_max_xy, dtype=float))


def near_target(scenario: Scenario, target_xy: np.ndarray, wrist_radius_m: float):
    """(push geometry, footprint, the other footprints) of each object the wrist would meet."""
    geometry = _geometry(scenario)
    for footprint, others in _near(_footprints(scenario), target_xy, wrist_radius_m):
        yield geometry, footprint, others


def _footprints(scenario: Scenario) -> list[np.ndarray]:
    return [o.footprint() for o in scenario.objects]


def _near(footprints: list[np.ndarray], target_xy: np.ndarray, wrist_radius_m: float):
    """(footprint, the other footprints) of each footprint within wrist_radius_m of target."""
    for i, footprint in enumerate(footprints):
        if polyline_polygon_distance(target_xy[None, :], footprint) < wrist_radius_m:
            yield footprint, footprints[:i] + footprints[i + 1:]


def target_class(scenario: Scenario, target_xy: np.ndarray, wrist_radius_m: float) -> str:
    """The worst class over the objects within wrist_radius_m of the target (module doc)."""
    worst = 'free'
    for geometry, footprint, others in near_target(scenario, target_xy, wrist_radius_m):
        need = clear_shift(footprint, BACK, target_xy, wrist_radius_m, geometry, MAX_PUSH_M)
        if room_along(footprint, BACK, [], geometry, MAX_PUSH_M) < need:
            found = 'wall'
        elif room_along(footprint, BACK, others, geometry, MAX_PUSH_M) < need:
            found = 'neighbour'
        else:
            found = 'back'
        worst = min(worst, found, key=CLASSES.index)
    return worst


@dataclass(frozen=True)
class ArmReach:
    """Where the wrist can stand: the interactive planner's arm reach layer, built offline."""

    forbidden: np.ndarray     # bool, rows = y: the arm's body would come too near the cabinet
    origin: np.ndarray        # world xy of the grid's corner, m
    resolution_m: float

    @classmethod
    def from_params(cls, p) -> ArmReach:
        """The layer the planner with these values computes at start-up (about a second)."""
        lo, hi = workspace_from_params(p)
        n = int(p.grid_size)
        resolution_m = float((hi - lo)[0] / n)
        clearance = arm_clearance_from_params(p, lo, resolution_m, (n, n))
        return cls(arm_reach_floor(clearance, p.arm_clearance_m) >= 1.0, lo, resolution_m)

    def allows(self, xy: np.ndarray) -> bool:
        """Whether the wrist may stand at xy (world, m): in the map and not forbidden."""
        col, row = (int(v) for v in np.floor((np.asarray(xy) - self.origin) / self.resolution_m))
        rows, cols = self.forbidden.shape
        return 0 <= row < rows and 0 <= col < cols and not self.forbidden[row, col]


def planner_values(params_file: pathlib.Path | None = None):
    """The interactive planner's values in a graph run with this file (default: installed)."""
    from paip_bringup.graph import PAIP_PLANNER, default_params_file, effective_params
    from paip_bringup.params import recorded_parameters
    from paip_planner.interactive_planner_node import PARAMS   # the node's table, its defaults
    document = effective_params((PAIP_PLANNER,), params_file or default_params_file(), {})
    return recorded_parameters(PARAMS, document, PAIP_PLANNER.name)


class PushRooms:
    """Whether single pushes clear a target, with room_along split per obstacle and cached.

    room_along stops at the first sampled shift that meets a wall or any obstacle, so its
    answer is the least of its answers against each obstacle alone; a two-push search moves one
    object at a time, and only the rooms against that object change. Why: checking every
    layout afresh took a minute and a half a cabinet.
    """

    def __init__(self, geometry: PushGeometry, target_xy: np.ndarray, wrist_radius_m: float,
                 staging_ok: Callable[[np.ndarray], bool] | None = None) -> None:
        self.geometry, self.target_xy, self.wrist_radius_m = geometry, target_xy, wrist_radius_m
        self.staging_ok = staging_ok
        self.directions = entrance_side_directions(geometry)
        self._cache: dict[tuple, float] = {}

    def push_clears(self, footprint: np.ndarray, direction: np.ndarray,
                    others: list[np.ndarray]) -> bool:
        """Whether pushing this object alone along direction clears the target.

        Room for the push it needs, and, with ``staging_ok``, a start the wrist can stand at:
        behind the object's rear face on the line through the target, where the planner
        stages a clearing push (MotionIntention._decide_push).
        """
        need = self._need(footprint, direction)
        if not np.isfinite(need):
            return False
        staging = staging_point(footprint, self.target_xy, direction, self.geometry.clearance_m)
        if self.staging_ok is not None and not self.staging_ok(staging):
            return False
        return all(self._room(footprint, direction, o, need) >= need - ROOM_TOLERANCE_M
                   for o in [None, *others])

    def layout_clears(self, footprints: list[np.ndarray]) -> bool:
        """Whether every footprint near the target clears it pushed alone, the others in place."""
        return all(any(self.push_clears(footprint, d, others) for d in self.directions)
                   for footprint, others in _near(footprints, self.target_xy,
                                                  self.wrist_radius_m))

    def _need(self, footprint: np.ndarray, direction: np.ndarray) -> float:
        key = ('need', footprint.tobytes(), direction.tobytes())
        if key not in self._cache:
            self._cache[key] = clear_shift(footprint, direction, self.target_xy,
                                           self.wrist_radius_m, self.geometry, MAX_PUSH_M)
        return self._cache[key]

    def _room(self, footprint: np.ndarray, direction: np.ndarray, obstacle: np.ndarray | None,
              cap_m: float) -> float:
        """Room against the walls (obstacle None) or against one obstacle, up to cap_m."""
        if obstacle is not None and not _may_meet(footprint, direction, obstacle, cap_m):
            return cap_m
        key = ('room', footprint.tobytes(), direction.tobytes(),
               None if obstacle is None else obstacle.tobytes(), cap_m)
        if key not in self._cache:
            self._cache[key] = room_along(footprint, direction,
                                          [] if obstacle is None else [obstacle],
                                          self.geometry, cap_m)
        return self._cache[key]


def _may_meet(footprint: np.ndarray, direction: np.ndarray, obstacle: np.ndarray,
              cap_m: float) -> bool:
    """Whether the obstacle's box overlaps the box the footprint sweeps over cap_m."""
    swept = np.vstack([footprint, footprint + cap_m * direction])
    return bool(np.all(obstacle.min(axis=0) <= swept.max(axis=0) + 1e-6)
                and np.all(swept.min(axis=0) <= obstacle.max(axis=0) + 1e-6))


def entrance_side_directions(geometry: PushGeometry) -> np.ndarray:
    """The push directions from sideways to straight back (none towards the entrance)."""
    angles = np.arange(geometry.directions) * (2.0 * np.pi / geometry.directions)
    directions = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    return directions[directions @ BACK > -1e-9]


def single_pushes_clear(scenario: Scenario, target_xy: np.ndarray, wrist_radius_m: float,
                        staging_ok: Callable[[np.ndarray], bool] | None = None) -> bool:
    """Whether every object near the target clears it pushed alone from the entrance side.

    Each object in its own best direction, the others where they stand (module doc).
    ``staging_ok(xy)``: whether the wrist can stand where that push starts (ArmReach.allows);
    None: anywhere.
    """
    rooms = PushRooms(_geometry(scenario), target_xy, wrist_radius_m, staging_ok)
    return rooms.layout_clears(_footprints(scenario))


def two_pushes_clear(scenario: Scenario, target_xy: np.ndarray, wrist_radius_m: float,
                     staging_ok: Callable[[np.ndarray], bool] | None = None,
                     fractions: tuple[float, ...] = (1.0 / 3.0, 2.0 / 3.0, 1.0)) -> bool:
    """Whether one push of some object first, then single pushes, clear the target.

    The first push moves any one object (a neighbour jamming the host, or a host itself)
    through its centroid along an entrance-side direction, by each of ``fractions`` of the
    room it has there, from a staging point the wrist can stand at; after it the cabinet must
    clear as single_pushes_clear says. Why: what a plan of two pushes (the neighbour first)
    could win, before anyone builds one; it is a bound, as the arm is assumed to reach each
    staging point with the other objects in place.
    """
    geometry = _geometry(scenario)
    footprints = _footprints(scenario)
    rooms = PushRooms(geometry, target_xy, wrist_radius_m, staging_ok)
    for i, footprint in enumerate(footprints):
        others = footprints[:i] + footprints[i + 1:]
        centroid = footprint.mean(axis=0)
        for d in rooms.directions:
            room = room_along(footprint, d, others, geometry, MAX_PUSH_M)
            if room < geometry.step_m:
                continue
            start = staging_point(footprint, centroid, d, geometry.clearance_m)
            if staging_ok is not None and not staging_ok(start):
                continue
            for fraction in fractions:
                moved = footprints[:i] + [footprint + fraction * room * d] + footprints[i + 1:]
                if rooms.layout_clears(moved):
                    return True
    return False


def cabinet_class(scenario: Scenario, wrist_radius_m: float) -> str:
    """The worst class over the cabinet's targets."""
    return min((target_class(scenario, np.asarray(t[:2], dtype=float), wrist_radius_m)
                for t in scenario.targets), key=CLASSES.index)


def load_outcomes(paths: list[pathlib.Path], planner: str) -> dict[tuple[str, int], list[bool]]:
    """(condition, seed) -> successes of the planner's episodes, every run of every file kept."""
    outcomes: dict[tuple[str, int], list[bool]] = defaultdict(list)
    for (condition, who, seed), line in episode_lines(paths, ('condition', 'planner', 'seed')):
        if who == planner:
            outcomes[(condition, seed)].append(bool(line['success']))
    return outcomes


def report(experiment: str, seeds: range, wrist_radius_m: float,
           outcomes: dict[tuple[str, int], list[bool]],
           target_placement: str = DEFAULT_TARGET_PLACEMENT,
           reach: ArmReach | None = None, two_pushes: bool = False) -> str:
    """Markdown: one row per cabinet outside 'back'/'free' or with a failure, then totals.

    With ``reach``, a second verdict: one push at a time clears, each started where the arm
    can stand. With ``two_pushes``, where no single push does, a third: two pushes do
    (two_pushes_clear, seconds a cabinet), started where the arm can stand when ``reach`` is
    given.
    """
    rows = ['| cabinet | class | one object at a time clears | ... from where the arm reaches '
            '| two pushes clear | episodes (success) |', '|---|---|---|---|---|---|']
    totals: dict[str, list[int]] = {c: [0, 0, 0] for c in CLASSES}   # cabinets, episodes, wins
    blocked = {'no single push clears': [0, 0, 0],       # cabinets, episodes, wins
               'no single push the arm can start clears': [0, 0, 0],
               'no single push the arm can start clears, two pushes do': [0, 0, 0]}
    judge = None if reach is None else reach.allows
    for condition in conditions(experiment, target_placement):
        if 'scenario_file' in condition.scenario:
            continue
        for seed in seeds:
            scenario = generate(GeneratorConfig(seed=seed, **condition.scenario))
            found = cabinet_class(scenario, wrist_radius_m)
            runs = outcomes.get((condition.name, seed), [])
            total = totals[found]
            total[0] += 1
            total[1] += len(runs)
            total[2] += sum(runs)
            if found not in ('wall', 'neighbour') and all(runs):
                continue
            verdicts = ['yes', 'yes', '-']
            if found in ('wall', 'neighbour'):
                targets = [np.asarray(t[:2], dtype=float) for t in scenario.targets]
                verdicts[:2] = ['yes' if all(single_pushes_clear(
                    scenario, t, wrist_radius_m, j) for t in targets) else 'no'
                    for j in (None, judge)]
                if reach is None:
                    verdicts[1] = '-'
                if two_pushes and 'no' in verdicts[:2]:
                    verdicts[2] = 'yes' if all(two_pushes_clear(
                        scenario, t, wrist_radius_m, judge) for t in targets) else 'no'
            counted = (verdicts[0] == 'no', verdicts[1] == 'no',
                       verdicts[1] == 'no' and verdicts[2] == 'yes')
            for is_counted, count in zip(counted, blocked.values()):
                if is_counted:
                    count[0] += 1
                    count[1] += len(runs)
                    count[2] += sum(runs)
            shown = ', '.join('yes' if r else 'no' for r in runs) or '-'
            rows.append(f'| {condition.name} seed {seed} | {found} | {verdicts[0]} | '
                        f'{verdicts[1]} | {verdicts[2]} | {shown} |')
    rows += ['', '| class | cabinets | episodes | success |', '|---|---|---|---|']
    for name, (cabinets, episodes, wins) in totals.items():
        rate = f'{wins}/{episodes}' if episodes else '-'
        rows.append(f'| {name} | {cabinets} | {episodes} | {rate} |')
    for name, (cabinets, episodes, wins) in blocked.items():
        if (reach is None and 'arm' in name) or (not two_pushes and 'two' in name):
            continue
        rate = f'{wins}/{episodes}' if episodes else '-'
        rows.append(f'| {name} (of wall, neighbour) | {cabinets} | {episodes} | {rate} |')
    return '\n'.join(rows) + '\n'


def main(argv: list[str] | None = None) -> int:
    """Classify an experiment's generated cabinets; count successes per class from results."""
    parser = argparse.ArgumentParser(prog='paip target-clearance',
                                     description=__doc__.splitlines()[0])
    parser.add_argument('experiment', choices=('e3', 'e4'))
    parser.add_argument('--seed', type=int, default=0, help='first scenario seed')
    parser.add_argument('--episodes', type=int, default=6, help='seeds per condition')
    parser.add_argument('--wrist-radius-m', type=float, default=0.055,
                        help="the wrist's radius around the control point, m (the planner's "
                             'wrist_radius_m)')
    parser.add_argument('--planner', default='paip', help='whose results to count')
    parser.add_argument('--target-placement', choices=TARGET_PLACEMENTS,
                        default=DEFAULT_TARGET_PLACEMENT,
                        help='as given to paip experiment (the cabinets are generated again)')
    parser.add_argument('--params-file', type=pathlib.Path, default=None,
                        help="graph parameters whose planner's arm reach layer judges the "
                             'staging points (default: the installed paip_bringup.yaml)')
    parser.add_argument('--no-arm-reach', action='store_true',
                        help="skip the verdict with the arm's reach (no PyBullet)")
    parser.add_argument('--two-pushes', action='store_true',
                        help='where no single push clears, judge whether two do (one object '
                             'moved first; minutes for a whole experiment)')
    parser.add_argument('results', nargs='*', type=pathlib.Path,
                        help='episodes.jsonl files or folders of paip experiment')
    args = parser.parse_intermixed_args(argv)   # results may follow the options
    if args.episodes < 1 or not 0.0 < args.wrist_radius_m < 0.5:
        parser.error('--episodes must be >= 1 and --wrist-radius-m in (0, 0.5)')
    try:
        outcomes = load_outcomes(args.results, args.planner)
        reach = None if args.no_arm_reach else ArmReach.from_params(
            planner_values(args.params_file))
    except (OSError, ValueError) as error:
        print(f'paip target-clearance: {error}', file=sys.stderr)
        return 2
    sys.stdout.write(report(args.experiment, range(args.seed, args.seed + args.episodes),
                            args.wrist_radius_m, outcomes, args.target_placement, reach,
                            args.two_pushes))
    return 0


if __name__ == '__main__':
    sys.exit(main())
