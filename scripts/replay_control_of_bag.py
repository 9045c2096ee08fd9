"""Replay a recorded episode's plans against the same cabinet in-process: bridge + controller.

    python scripts/replay_control_of_bag.py EPISODE_DIR [--until S] [--set name=value ...]

EPISODE_DIR is an episode folder of `paip experiment ... --record` (its params.yaml and bag/).
The bridge's world (paip_sim_bridge.bridge_core) and the controller (paip_control.controller)
are built from the episode's own parameters and stepped in lockstep, torque from each state
applied in the next step as the graph does; the plans come from the bag at their stamps and the
skin at the bridge's tactile rate. So the planner is open loop here (its plans do not answer the
replayed arm), and a replay matches the recording only while the arm does: the script prints
where the two part, and what the arm's body did against the cabinet (the elbow's clearance,
the swing of the arm's self-motion), for one controller parameter changed with --set.
Why: a catastrophe in a full run is a tail event that 6 single runs of the cabinet did not
reproduce; in-process, one parameter can be changed with the plans held fixed.
"""
from __future__ import annotations

import argparse
import pathlib
from collections.abc import Sequence

import numpy as np
import yaml
from rosbags.highlevel import AnyReader

from paip_bringup.params import recorded_parameters
from paip_control import impedance_controller_node
from paip_control.controller_params import controller_from_params
from paip_control.safety import strongest_contact
from paip_sim_bridge import sim_bridge_node
from paip_sim_bridge.bridge_core import SimBridge
from paip_sim_bridge.bridge_params import bridge_config_from_params, scenario_from_params


def recorded_plans(bag: pathlib.Path) -> tuple[list, np.ndarray]:
    """(stamp, N x 2 points) of every plan, and (stamp, q...) of every joint state."""
    plans, joints = [], []
    with AnyReader([bag]) as reader:
        conns = [c for c in reader.connections if c.topic in ('/paip/plan', '/joint_states')]
        for conn, _, raw in reader.messages(connections=conns):
            msg = reader.deserialize(raw, conn.msgtype)
            stamp = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
            if conn.topic == '/paip/plan':
                plans.append((stamp, np.array([[ps.pose.position.x, ps.pose.position.y]
                                               for ps in msg.poses]).reshape(-1, 2)))
            else:
                joints.append((stamp, *msg.position))
    plans.sort(key=lambda item: item[0])
    return plans, np.array(joints)


def replay(episode: pathlib.Path, until_s: float, overrides: Sequence[str] = (),
           plan_shift_s: float = 0.0) -> dict:
    """Step the episode's cabinet and controller to until_s (or a catastrophe); the log."""
    recorded = yaml.safe_load((episode / 'params.yaml').read_text())
    bp = recorded_parameters(sim_bridge_node.PARAMS, recorded, 'sim_bridge')
    cp = recorded_parameters(impedance_controller_node.PARAMS, recorded,
                             'impedance_controller', overrides)
    plans, joints = recorded_plans(episode / 'bag')
    plans = [(stamp + plan_shift_s, points) for stamp, points in plans]
    bridge = SimBridge(bridge_config_from_params(bp), scenario_from_params(bp))
    controller = controller_from_params(cp)
    tact_every = max(1, int(round(bp.physics_hz / bp.tactile_rate_hz)))
    log = {'t': [], 'clearance': [], 'q': [], 'force': [], 'yield': [], 'reason': [],
           'damping_scale': []}
    i = 0
    try:
        while bridge.sim_time_s < until_s and not bridge.episode().catastrophic:
            t = bridge.sim_time_s
            if bridge.steps % tact_every == 0:
                skin = bridge.tactile()
                controller.set_contact(strongest_contact(list(skin.forces_n),
                                                         [tuple(n) for n in skin.normals]), t)
            while i < len(plans) and plans[i][0] <= t:
                controller.set_plan(plans[i][1], t)
                i += 1
            js = bridge.joint_state()
            result = controller.update(js.position, js.velocity, t)
            if result.command is None:
                bridge.hold()
            else:
                bridge.set_command(result.command.tau)
            bridge.step()
            log['t'].append(t)
            log['clearance'].append(result.body_clearance_m)
            log['q'].append(js.position.copy())
            log['force'].append(result.force_n)
            log['yield'].append(result.body_yield)
            log['reason'].append(result.reason)
            log['damping_scale'].append(1.0 if result.command is None
                                        else result.command.damping_scale)
        log['episode'] = bridge.episode()
        log['strongest'] = bridge.strongest_contact()
    finally:
        controller.model.close()
        bridge.close()
    log['recorded_joints'] = joints
    return log


def report(log: dict) -> None:
    """Where the replay parts from the recording and what the arm's body did."""
    t = np.asarray(log['t'])
    q = np.asarray(log['q'])
    clearance = np.asarray(log['clearance'])
    rec = log['recorded_joints']
    rec_q = np.array([np.interp(t, rec[:, 0], rec[:, 1 + j]) for j in range(q.shape[1])]).T
    apart = np.flatnonzero(np.max(np.abs(rec_q - q), axis=1) > 0.05)
    episode = log['episode']
    step_s = t[1] - t[0] if len(t) > 1 else 1.0 / 240.0
    print(f'replayed {t[-1]:.2f} s; catastrophic {episode.catastrophic} '
          f'{list(episode.events)}; strongest contact now: {log["strongest"]}')
    print('parts from the recording (a joint 0.05 rad off) at',
          'never' if len(apart) == 0 else f'{t[apart[0]]:.2f} s')
    print(f'body clearance: min {1e3 * clearance.min():.1f} mm, in the 2 cm band '
          f'{np.sum(clearance < 0.02) * step_s:.2f} s, yielding '
          f'{np.sum(log["yield"]) * step_s:.2f} s')
    scale = np.asarray(log['damping_scale'])
    print(f'damping scale: min {scale.min():.2f}, below 1 for '
          f'{np.sum(scale < 1.0) * step_s:.2f} s')
    for start in np.arange(0.0, t[-1], 5.0):
        sel = (t >= start) & (t < start + 5.0)
        swing = np.ptp(q[sel, 0]) if np.any(sel) else 0.0
        print(f'  {start:4.0f} to {start + 5:3.0f} s: joint 1 swing {swing:.3f} rad, min '
              f'clearance {1e3 * clearance[sel].min():6.1f} mm, max skin force '
              f'{np.max(np.asarray(log["force"])[sel]):5.1f} N')


def main() -> None:
    """Replay one episode and print the report."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('episode', type=pathlib.Path)
    parser.add_argument('--until', type=float, default=60.0, help='sim time to stop at, s')
    parser.add_argument('--plan-shift', type=float, default=0.0,
                        help='every plan this much later (sim s): another sample of the same '
                             'episode')
    parser.add_argument('--set', nargs='*', default=[], metavar='NAME=VALUE',
                        help="impedance_controller parameters to change")
    args = parser.parse_args()
    report(replay(args.episode, args.until, args.set, args.plan_shift))


if __name__ == '__main__':
    main()
