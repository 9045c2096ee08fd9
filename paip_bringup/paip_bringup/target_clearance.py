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
least two objects have to move together, or one has to be pulled. With results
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

import numpy as np

from paip_bringup.compare import episode_lines
from paip_bringup.experiments import conditions
from paip_planner.polygons import polyline_polygon_distance
from paip_planner.push_direction import PushGeometry, clear_shift, room_along
from paip_sim_bridge.scenario import (DEFAULT_TARGET_PLACEMENT, TARGET_PLACEMENTS,
                                      GeneratorConfig, Scenario, generate)

CLASSES = ('wall', 'neighbour', 'back', 'free')   # worst first
BACK = np.array([0.0, 1.0])                         # from the entrance towards the back wall
MAX_PUSH_M = 0.3


def near_target(scenario: Scenario, target_xy: np.ndarray, wrist_radius_m: float):
    """(push geometry, footprint, the other footprints) of each object the wrist would meet."""
    geometry = PushGeometry(np.asarray(scenario.workspace_min_xy, dtype=float),
                            np.asarray(scenario.workspace_max_xy, dtype=float))
    footprints = [o.footprint() for o in scenario.objects]
    for i, footprint in enumerate(footprints):
        if polyline_polygon_distance(target_xy[None, :], footprint) < wrist_radius_m:
            yield geometry, footprint, footprints[:i] + footprints[i + 1:]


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


def single_pushes_clear(scenario: Scenario, target_xy: np.ndarray, wrist_radius_m: float) -> bool:
    """Whether every object near the target clears it pushed alone from the entrance side.

    Each object in its own best direction, the others where they stand (module doc).
    """
    for geometry, footprint, others in near_target(scenario, target_xy, wrist_radius_m):
        angles = np.arange(geometry.directions) * (2.0 * np.pi / geometry.directions)
        directions = np.stack([np.cos(angles), np.sin(angles)], axis=1)
        if not any(room_along(footprint, d, others, geometry, MAX_PUSH_M)
                   >= clear_shift(footprint, d, target_xy, wrist_radius_m, geometry, MAX_PUSH_M)
                   for d in directions[directions @ BACK > -1e-9]):   # sideways to back
            return False
    return True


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
           target_placement: str = DEFAULT_TARGET_PLACEMENT) -> str:
    """Markdown: one row per cabinet outside 'back'/'free' or with a failure, then totals."""
    rows = ['| cabinet | class | one object at a time clears | episodes (success) |',
            '|---|---|---|---|']
    totals: dict[str, list[int]] = {c: [0, 0, 0] for c in CLASSES}   # cabinets, episodes, wins
    blocked = [0, 0, 0]     # cabinets no single push clears: cabinets, episodes, wins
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
            if found in ('wall', 'neighbour') or not all(runs):
                single = 'yes'
                if found in ('wall', 'neighbour'):
                    single = 'yes' if all(single_pushes_clear(
                        scenario, np.asarray(t[:2], dtype=float), wrist_radius_m)
                        for t in scenario.targets) else 'no'
                if single == 'no':
                    blocked[0] += 1
                    blocked[1] += len(runs)
                    blocked[2] += sum(runs)
                shown = ', '.join('yes' if r else 'no' for r in runs) or '-'
                rows.append(f'| {condition.name} seed {seed} | {found} | {single} | {shown} |')
    rows += ['', '| class | cabinets | episodes | success |', '|---|---|---|---|']
    for name, (cabinets, episodes, wins) in totals.items():
        rate = f'{wins}/{episodes}' if episodes else '-'
        rows.append(f'| {name} | {cabinets} | {episodes} | {rate} |')
    rate = f'{blocked[2]}/{blocked[1]}' if blocked[1] else '-'
    rows.append(f'| no single push clears (of wall, neighbour) | {blocked[0]} | {blocked[1]} '
                f'| {rate} |')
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
    parser.add_argument('results', nargs='*', type=pathlib.Path,
                        help='episodes.jsonl files or folders of paip experiment')
    args = parser.parse_intermixed_args(argv)   # results may follow the options
    if args.episodes < 1 or not 0.0 < args.wrist_radius_m < 0.5:
        parser.error('--episodes must be >= 1 and --wrist-radius-m in (0, 0.5)')
    try:
        outcomes = load_outcomes(args.results, args.planner)
    except (OSError, ValueError) as error:
        print(f'paip target-clearance: {error}', file=sys.stderr)
        return 2
    sys.stdout.write(report(args.experiment, range(args.seed, args.seed + args.episodes),
                            args.wrist_radius_m, outcomes, args.target_placement))
    return 0


if __name__ == '__main__':
    sys.exit(main())
