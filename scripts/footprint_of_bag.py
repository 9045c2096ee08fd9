"""One memory-pool object's footprint against the true objects under it, over a recorded episode.

Usage: python scripts/footprint_of_bag.py BAG POOL_ID [--every-s 1.5]   (after `source env.sh`)
One row every --every-s of sim time: the pool object's state, operability, centroid and
footprint extent (x and y, m), the true objects whose centres its footprint holds (the pool
merges neighbours a proximity hit bridges, so it may be several), the first such object's
extent, and whether the task target lies inside the pool's footprint and inside any true
object. Written to see whether "task target lies inside inoperable object N" (UNREACHABLE)
rests on a footprint that lags the pushed object (HISTORY, "The footprint behind 9 s5's
UNREACHABLE").
"""
import argparse

import numpy as np
from paip_bringup.recording import read_bag
from paip_bringup.ros_messages import stamp_seconds
from paip_planner.polygons import point_in_polygon

TOPICS = {'/paip/objects', '/paip/sim/ground_truth', '/paip/sim/episode'}


def outline(obj) -> np.ndarray:
    """The object's footprint as an (N, 2) array, world xy, m."""
    return np.array([[p.x, p.y] for p in obj.footprint.points]).reshape(-1, 2)


def extent(xy: np.ndarray) -> str:
    """'x [a, b] y [c, d]' of a point set."""
    return (f'x [{xy[:, 0].min():.3f}, {xy[:, 0].max():.3f}] '
            f'y [{xy[:, 1].min():.3f}, {xy[:, 1].max():.3f}]')


def row(t_s: float, pool_obj, truth, target: np.ndarray | None) -> str:
    """The row for one /paip/objects message."""
    hull = outline(pool_obj)
    if len(hull) < 3:
        return f'{t_s:5.1f} s: pool object {pool_obj.id} has no footprint yet'
    under = [o for o in truth.objects
             if point_in_polygon(np.array([o.pose.position.x, o.pose.position.y]), hull)]
    text = (f'{t_s:5.1f} s: pool {pool_obj.id} state {pool_obj.state} operable '
            f'{pool_obj.operable} c ({pool_obj.centroid.x:.3f}, {pool_obj.centroid.y:.3f}) '
            f'{extent(hull)} | truth under it {[o.id for o in under]}')
    if under:
        text += f', object {under[0].id} {extent(outline(under[0]))}'
    if target is not None:
        in_truth = [o.id for o in truth.objects if point_in_polygon(target, outline(o))]
        text += (f' | target in pool {point_in_polygon(target, hull)}, '
                 f'in truth {in_truth or "none"}')
    return text


def main() -> None:
    """Read the bag and print the rows."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('bag')
    parser.add_argument('pool_id', type=int, help='the pool object (its id on /paip/objects)')
    parser.add_argument('--every-s', type=float, default=1.5, help='sim seconds between rows')
    args = parser.parse_args()
    last_s, truth, target = -np.inf, None, None
    for topic, _, msg in read_bag(args.bag, TOPICS):
        if topic == '/paip/sim/ground_truth':
            truth = msg
        elif topic == '/paip/sim/episode' and msg.targets:
            target = np.array([msg.targets[0].x, msg.targets[0].y])
        elif topic == '/paip/objects' and truth is not None:
            t_s = stamp_seconds(msg.header.stamp)
            mine = [o for o in msg.objects if o.id == args.pool_id]
            if mine and t_s - last_s >= args.every_s:
                last_s = t_s
                print(row(t_s, mine[0], truth, target))


if __name__ == '__main__':
    main()
