"""Rebuild the memory pool from a recorded episode's skin, offline, and set it against the truth.

Usage: python scripts/perception_of_bag.py BAG [--params FILE] [--set NAME=VALUE ...]
       [--every-s 5] [--verdicts]   (after `source env.sh`; the bag recorded with `paip graph
       --record-proximity`, since the pool is built from the e-skin's rays)
Feeds the bag's /paip/ee_odom, /joint_states, /paip/tactile and /paip/proximity, in the order
they were recorded, to a PerceptionCore configured as the episode's tactile_estimator was
(FILE: the episode's params.yaml, by default the one next to the bag; `--set` overrides one
parameter, e.g. `--set cluster_radius_m=0.01`). Prints every --every-s of sim time the
number of pool objects and the widest footprint, then per pool object, for the rebuilt pool
and for the one the node published last: state, samples, operability, the footprint's width
(its largest corner-to-corner distance) and the true objects whose centres it holds. Written
to measure how the pool segments touching neighbours (HISTORY, "The footprint behind 9 s5's
UNREACHABLE"), one configuration against another on the same skin data. --verdicts also
prints each stall as the rebuilt pool proves it: the test (stall bound or blocked), the force,
how far the object had been pushed, its theta, and the true objects at it with their extents
(a jam: a light object pushed several cm, against a wall or a neighbour). The pushes are
those of the recorded episode, so a rebuilt pool is what the node would have believed, not
what a loop with that configuration would have done.
"""
import argparse
import pathlib
from types import SimpleNamespace

import numpy as np
import yaml
from paip_bringup.recording import read_bag
from paip_bringup.params import ParameterError, recorded_parameters
from paip_bringup.ros_messages import stamp_seconds
from paip_perception.tactile_estimator_node import (PARAMS, ee_state_of, perception_core,
                                                    proximity_scan_of, tactile_frame_of)
from paip_planner.polygons import point_in_polygon, polyline_polygon_distance

TOUCH_M = 0.01   # --verdicts: the true objects within this of the pool's footprint
TOPICS = {'/paip/ee_odom', '/joint_states', '/paip/tactile', '/paip/proximity',
          '/paip/objects', '/paip/sim/ground_truth'}


def parameters(params_file: pathlib.Path, overrides: list[str]) -> SimpleNamespace:
    """The node's defaults, the episode's file over them, the overrides over that."""
    document = yaml.safe_load(params_file.read_text()) if params_file.exists() else {}
    try:
        return recorded_parameters(PARAMS, document, 'tactile_estimator', overrides)
    except ParameterError as error:
        raise SystemExit(f'--set {error}') from None


def width_m(footprint: np.ndarray) -> float:
    """Largest distance between two footprint corners, m."""
    if len(footprint) < 2:
        return 0.0
    return float(np.max(np.linalg.norm(footprint[:, None] - footprint[None], axis=2)))


def truth_under(footprint: np.ndarray, truth) -> list[int]:
    """Ids of the true objects whose centres lie inside the footprint."""
    if truth is None or len(footprint) < 3:
        return []
    return [o.id for o in truth.objects
            if point_in_polygon(np.array([o.pose.position.x, o.pose.position.y]), footprint)]


def describe(rows, truth) -> list[str]:
    """One line per object: (id, state, samples, operable, footprint) tuples."""
    return [f'  {oid:3d}: state {state} samples {samples:4d} operable {operable!s:5} width '
            f'{width_m(fp) * 100:5.1f} cm, true objects under it {truth_under(fp, truth)}'
            for oid, state, samples, operable, fp in rows]


def extent(footprint: np.ndarray) -> str:
    """The footprint's bounding box, as text (m, to the mm)."""
    lo, hi = footprint.min(axis=0), footprint.max(axis=0)
    return f'x {lo[0]:.3f} to {hi[0]:.3f}, y {lo[1]:.3f} to {hi[1]:.3f} m'


def verdict_line(core, oid: int, stamp_s: float, truth) -> str:
    """One stall of the rebuilt pool, and the true objects within TOUCH_M of its footprint."""
    obj = core.pool.objects[oid]
    est, footprint = obj.estimator, obj.footprint()
    line = (f'{stamp_s:5.1f} s: object {oid} stalled ({est.stall_test}, {est.stall_force_n:.1f} '
            f'N), pushed {obj.path_m * 100:.1f} cm ({np.linalg.norm(obj.displacement) * 100:.1f}'
            f' cm net), theta {np.round(est.theta, 1).tolist()}, pool {extent(footprint)}')
    if truth is None:
        return line
    touching = []
    for o in truth.objects:
        shape = np.array([[q.x, q.y] for q in o.footprint.points]).reshape(-1, 2)
        closed = np.vstack([shape, shape[:1]])   # the outline as a polyline, every edge
        if len(shape) >= 3 and polyline_polygon_distance(closed, footprint) <= TOUCH_M:
            touching.append(f'{o.id} ({extent(shape)}, theta {np.round(o.theta, 1).tolist()})')
    return line + '; true objects at it: ' + ('; '.join(touching) or 'none')


def main() -> None:
    """Replay the bag into the core and print the comparison."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('bag', type=pathlib.Path)
    parser.add_argument('--params', type=pathlib.Path, default=None,
                        help="the episode's parameters file (default: BAG/../params.yaml)")
    parser.add_argument('--set', action='append', default=[], metavar='NAME=VALUE',
                        help='override one tactile_estimator parameter')
    parser.add_argument('--every-s', type=float, default=5.0, help='sim seconds between rows')
    parser.add_argument('--verdicts', action='store_true',
                        help='print each stall of the rebuilt pool and the truth beside it')
    args = parser.parse_args()
    p = parameters(args.params or args.bag.parent / 'params.yaml', args.set)
    workspace, core = perception_core(p)
    truth, published, scans, last_s = None, None, 0, -np.inf
    for topic, _, msg in read_bag(args.bag, TOPICS):
        if topic == '/paip/sim/ground_truth':
            truth = msg
        elif topic == '/paip/objects':
            published = msg
        elif topic == '/paip/ee_odom':
            ee, _ = ee_state_of(msg)
            if ee is not None:
                core.on_ee(ee)
        elif topic == '/joint_states':
            core.on_joint_state(list(msg.name), list(msg.position), list(msg.velocity),
                                stamp_seconds(msg.header.stamp))
        elif topic == '/paip/tactile':
            frame = tactile_frame_of(msg, workspace)[0]
            for oid, _, outcome in core.on_tactile(frame):
                if args.verdicts and outcome == 'stall':
                    print(verdict_line(core, oid, frame.stamp_s, truth))
        else:
            scan, _ = proximity_scan_of(msg, workspace)
            if scan is None:
                continue
            core.on_proximity(scan)
            scans += 1
            if scan.stamp_s - last_s >= args.every_s:
                last_s = scan.stamp_s
                views = core.views()
                widest = max((width_m(v.footprint) for v in views), default=0.0)
                print(f'{scan.stamp_s:5.1f} s: {len(views)} pool objects, widest '
                      f'{widest * 100:.1f} cm')
    if scans == 0:
        raise SystemExit(f'{args.bag}: no /paip/proximity in the bag (record it with '
                         '`paip graph --record-proximity`)')
    print('rebuilt pool:')
    print('\n'.join(describe([(v.id, v.state, v.samples, v.operable, v.footprint)
                              for v in core.views()], truth)))
    if published is not None:
        print('published pool (the node, last message):')
        print('\n'.join(describe([(o.id, o.state, o.sample_count, o.operable,
                                   np.array([[q.x, q.y] for q in o.footprint.points])
                                   .reshape(-1, 2)) for o in published.objects], truth)))


if __name__ == '__main__':
    main()
