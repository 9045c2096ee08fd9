"""What touches the arm over a recorded episode: per link, the skin's force, normal and object.

Usage: python scripts/contacts_of_bag.py BAG [--every-s 3] [--min-force-n 0.5]
(after `source env.sh`). One row every --every-s of sim time: the control point, its distance
to the target, the total skin force, and per link (strongest first) the force summed over its
units, the mean normal (from the object into the skin), the contact height and the nearest
object of the ground truth (by its centre). Then the ground truth's objects and the memory
pool as the episode ended. Written to see which link holds the arm in a lost episode (the
wrist's front, or the forearm at another object: HISTORY, "What holds 15 s5").
"""
import argparse
from collections import defaultdict

import numpy as np
from paip_bringup.recording import read_bag
from paip_bringup.ros_messages import stamp_seconds

TOPICS = {'/paip/tactile', '/paip/ee_odom', '/paip/sim/ground_truth', '/paip/sim/episode',
          '/paip/objects'}


def link_rows(tactile, truth, min_force_n: float) -> list[str]:
    """One 'link force normal height object' entry per touched link, strongest first."""
    by_link = defaultdict(list)
    for e in tactile.elements:
        if e.in_contact and e.normal_force_n >= min_force_n:
            by_link[e.link_name].append(e)
    rows = []
    for link, units in sorted(by_link.items(),
                              key=lambda kv: -sum(e.normal_force_n for e in kv[1])):
        force_n = sum(e.normal_force_n for e in units)
        normal = np.sum([[e.normal.x, e.normal.y, e.normal.z] for e in units], axis=0)
        normal /= np.linalg.norm(normal) + 1e-12
        point = np.mean([[e.contact_point.x, e.contact_point.y, e.contact_point.z]
                         for e in units], axis=0)
        nearest = ''
        if truth is not None and truth.objects:
            closest = min(truth.objects, key=lambda o: np.hypot(
                o.pose.position.x - point[0], o.pose.position.y - point[1]))
            nearest = f'object {closest.id}'
        rows.append(f'{link} {force_n:.1f} N n ({normal[0]:+.2f}, {normal[1]:+.2f}, '
                    f'{normal[2]:+.2f}) z {point[2]:.3f} m {nearest}')
    return rows


def main() -> None:
    """Read the bag and print the rows, then the final scene."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('bag')
    parser.add_argument('--every-s', type=float, default=3.0, help='sim seconds between rows')
    parser.add_argument('--min-force-n', type=float, default=0.5,
                        help='skin units below this force are left out, N')
    args = parser.parse_args()
    last_s, ee, truth, pool, episode = -np.inf, None, None, None, None
    for topic, _, msg in read_bag(args.bag, TOPICS):
        if topic == '/paip/ee_odom':
            ee = msg.pose.pose.position
        elif topic == '/paip/sim/ground_truth':
            truth = msg
        elif topic == '/paip/objects':
            pool = msg
        elif topic == '/paip/sim/episode':
            episode = msg
        elif topic == '/paip/tactile' and ee is not None:
            if stamp_seconds(msg.header.stamp) - last_s < args.every_s:
                continue
            last_s = stamp_seconds(msg.header.stamp)
            distance = ('' if episode is None or episode.distance_to_target_m < 0
                        else f' {episode.distance_to_target_m * 1e3:.0f} mm to the target')
            total_n = sum(e.normal_force_n for e in msg.elements if e.in_contact)
            print(f'{last_s:5.1f} s: ee ({ee.x:.3f}, {ee.y:.3f}){distance}, skin '
                  f'{total_n:.1f} N | ' + ' | '.join(link_rows(msg, truth, args.min_force_n)))
    if episode is not None:
        print('targets:', [(round(p.x, 3), round(p.y, 3)) for p in episode.targets])
    for o in truth.objects if truth is not None else []:
        print(f'truth object {o.id}: {o.shape} at ({o.pose.position.x:.3f}, '
              f'{o.pose.position.y:.3f}), theta {[round(float(v), 1) for v in o.theta]}')
    for o in pool.objects if pool is not None else []:
        print(f'pool object {o.id}: state {o.state} at ({o.centroid.x:.3f}, {o.centroid.y:.3f}),'
              f' theta {[round(float(v), 1) for v in o.theta]}, operable {o.operable}, '
              f'{o.sample_count} samples')


if __name__ == '__main__':
    main()
