"""Which way jam recovery could have pushed, at one moment of a recorded episode.

Usage: python scripts/push_choice_of_bag.py EPISODE_DIR [--at-s T] [--picture OUT.png]
(after `source env.sh`; EPISODE_DIR holds bag/ and params.yaml, as `paip experiment --record`
or `paip graph --record` write them). At sim time T (default: the first UNREACHABLE intent,
else the bag's end) it takes the memory pool, the cost map, the arm reach layer, the end
effector and the task target from the bag, builds the interactive planner's push chooser and
planner from the episode's own parameters (StagingConfig.from_params, GridPlanner.from_params)
and asks it what the node asks when a push jams (MotionIntention.update, then recover_jam).
Prints one row per candidate direction: its verdict (PushRefusals.VERDICTS), the push it needs,
its staging point and why that point is out of reach (the arm reach layer, an inoperable or
occupied cell, or only no connection), the room. The picture shows the map, the arm reach
layer, the pool's and the true footprints and the staging points by verdict.
Written for the E3 cabinets jam recovery found no push in (objects_9 seed 5, objects_15
seed 5; docs/results/HISTORY.md, "Jam recovery measured, why it finds no push, and the
pool's objects capped at 16 cm").
"""
import argparse
import pathlib
from types import SimpleNamespace

import numpy as np
import yaml
from paip_bringup.recording import read_bag
from paip_bringup.ros_messages import stamp_seconds
from paip_planner.motion_intent import UNREACHABLE, MotionIntention, StagingConfig
from paip_planner.planning_core import GridPlanner
from paip_planner.push_direction import OccupancyView, unit
from paip_planner.ros_convert import GridFrame, occupancy_to_cost, pool_from_msg

TOPICS = {'/paip/objects', '/paip/cost_map', '/paip/planner/arm_reach', '/paip/ee_odom',
          '/paip/sim/episode', '/paip/motion_intent', '/paip/sim/ground_truth'}


def planner_params(episode: pathlib.Path) -> SimpleNamespace:
    """The interactive planner's parameters as the episode ran them."""
    params = yaml.safe_load((episode / 'params.yaml').read_text())
    return SimpleNamespace(**params['interactive_planner']['ros__parameters'])


def first_unreachable_s(bag: pathlib.Path) -> float:
    """Sim time of the first UNREACHABLE intent, else of the bag's last intent."""
    last = 0.0
    for _, _, msg in read_bag(bag, {'/paip/motion_intent'}):
        last = stamp_seconds(msg.header.stamp)
        if msg.mode == UNREACHABLE:
            return last
    return last


def snapshot(bag: pathlib.Path, at_s: float) -> dict:
    """The latest message of each topic stamped at or before at_s."""
    latest = {}
    for topic, _, msg in read_bag(bag, TOPICS):
        stamp = getattr(msg, 'header', None)
        if stamp is not None and stamp_seconds(stamp.stamp) > at_s and topic in latest:
            continue
        latest[topic] = msg
    return latest


def grid_of(msg) -> np.ndarray:
    """An OccupancyGrid's values, rows = y."""
    return np.asarray(msg.data, dtype=np.int16).reshape(msg.info.height, msg.info.width)


def why_out_of_reach(xy: np.ndarray, frame: GridFrame, cost_map: np.ndarray,
                     arm: np.ndarray) -> str:
    """What makes a staging point unreachable for the planner."""
    c, r = (int(v) for v in np.floor(frame.to_cells(xy)))
    if not (0 <= r < cost_map.shape[0] and 0 <= c < cost_map.shape[1]):
        return 'outside the map'
    if arm[r, c] >= 100:
        return 'arm reach layer'
    if cost_map[r, c] >= 100:
        return 'inoperable cell'
    return f'cost {cost_map[r, c]}, not connected'


def main() -> None:
    """Rebuild the chooser at the moment and print its candidates."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('episode', type=pathlib.Path)
    parser.add_argument('--at-s', type=float, default=None, help='sim time, s')
    parser.add_argument('--picture', type=pathlib.Path, default=None)
    args = parser.parse_args()
    bag = args.episode / 'bag'
    at_s = args.at_s if args.at_s is not None else first_unreachable_s(bag)
    p = planner_params(args.episode)
    p.jam_recovery = True   # ask the chooser even where the episode ran without it
    snap = snapshot(bag, at_s)
    missing = sorted(TOPICS - {'/paip/sim/ground_truth'} - set(snap))
    if missing:
        raise SystemExit(f'{bag}: nothing on {", ".join(missing)} by {at_s:.1f} s')
    cmap, arm_msg = snap['/paip/cost_map'], snap['/paip/planner/arm_reach']
    origin = (cmap.info.origin.position.x, cmap.info.origin.position.y)
    frame = GridFrame(origin, cmap.info.resolution)
    values, arm = grid_of(cmap), grid_of(arm_msg)
    cost = np.maximum(occupancy_to_cost(cmap.data, cmap.info.width, cmap.info.height,
                                        p.unknown_cost), (arm >= 100).astype(float))
    planner = GridPlanner.from_params(p, frame.resolution_m)
    planner.set_map(cost)
    pose = snap['/paip/ee_odom'].pose.pose.position
    ee = np.array([pose.x, pose.y])
    episode = snap['/paip/sim/episode']
    target = np.array([episode.targets[0].x, episode.targets[0].y])
    start = planner.nearest_traversable(frame.to_cells(ee))

    def staging_ok(xy: np.ndarray) -> bool:
        return planner.reachable(start, frame.to_cells(xy))
    objects = pool_from_msg(snap['/paip/objects'])
    mi = MotionIntention(p.t_conf, p.footprint_margin_m,
                         staging=StagingConfig.from_params(p, p.workspace_min_xy,
                                                           p.workspace_max_xy))
    view = OccupancyView(values > 0, frame.origin, frame.resolution_m)
    intent = mi.update(target, np.zeros((0, 2)), objects, ee, at_s, staging_ok, view)
    print(f'at {at_s:.1f} s: end effector ({ee[0]:.3f}, {ee[1]:.3f}), target '
          f'({target[0]:.3f}, {target[1]:.3f}); intent: {intent.reason}')
    if not intent.staging:
        plan = mi.recover_jam(unit(target - ee), at_s)
        print('recover_jam: ' + (f'object {plan.object_id} along {np.round(plan.direction, 2)}'
                                 if plan is not None else mi.jam_note))
    for cand in mi.push_refusals.candidates:
        d = cand.direction
        line = f'  ({d[0]:+.2f}, {d[1]:+.2f}) {cand.verdict:20s}'
        if np.isfinite(cand.need_m):
            line += f' need {cand.need_m * 100:5.1f} cm'
        if cand.staging is not None:
            s = cand.staging
            line += f' staging ({s[0]:.3f}, {s[1]:.3f})'
            if cand.verdict == 'staging_unreachable':
                line += f': {why_out_of_reach(s, frame, values, arm)}'
        if np.isfinite(cand.room_m):
            line += f' room {cand.room_m * 100:5.1f} cm'
        print(line)
    if args.picture is not None:
        draw(args.picture, values, arm, frame, objects, snap.get('/paip/sim/ground_truth'),
             ee, target, mi.push_refusals.candidates)


def draw(path: pathlib.Path, values, arm, frame, objects, truth, ee, target, candidates):
    """The map, the arm reach layer, the footprints and the staging points by verdict."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    h, w = values.shape
    extent = (frame.origin[0], frame.origin[0] + w * frame.resolution_m,
              frame.origin[1], frame.origin[1] + h * frame.resolution_m)
    fig, ax = plt.subplots(figsize=(6, 6))
    ax.imshow(np.clip(values, 0, 100), origin='lower', extent=extent, cmap='Greys', vmin=0,
              vmax=100)
    ax.imshow(np.ma.masked_where(arm < 100, arm), origin='lower', extent=extent, cmap='Reds',
              alpha=0.25, vmin=0, vmax=100)
    for obj in objects:
        if len(obj.footprint) >= 3:
            ax.fill(*obj.footprint.T, fill=False, edgecolor='tab:blue')
    for obj in (truth.objects if truth is not None else []):
        xy = np.array([[q.x, q.y] for q in obj.footprint.points]).reshape(-1, 2)
        if len(xy) >= 3:
            ax.fill(*xy.T, fill=False, edgecolor='tab:green', linestyle='--')
    colours = {'staging_unreachable': 'tab:red', 'too_little_room': 'tab:orange',
               'partial': 'gold', 'enough': 'lime'}
    for cand in candidates:
        if cand.staging is not None:
            ax.plot(*cand.staging, 'o', color=colours[cand.verdict], markersize=5)
    ax.plot(*ee, 'k^', label='end effector')
    ax.plot(*target, 'r*', markersize=12, label='task target')
    ax.set_xlabel('x (m)')
    ax.set_ylabel('y (m)')
    ax.legend(loc='lower right', fontsize=7)
    fig.savefig(path, dpi=120, bbox_inches='tight')


if __name__ == '__main__':
    main()
