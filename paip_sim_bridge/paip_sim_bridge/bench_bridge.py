"""Benchmark: real-time factor of the bridge alone and the cost of each part of a step.

Runs the real `sim_bridge` node code in-process (the node is built from its parameters, its
timer is cancelled and the benchmark calls its step-and-publish path itself, as fast as
possible) and times every step: physics (hold controller, object dynamics, stepSimulation,
contact query and episode bookkeeping), the proximity cast (at proximity_rate_hz), the contact
sensing (at tactile_rate_hz) and publishing (/clock, /joint_states, /paip/ee_odom every step,
the rest at their rates). Nothing subscribes, so publishing cost is the sender's side only.

    paip bench-bridge --objects 15 --rays 256 --seconds 20 --out DIR
"""
from __future__ import annotations

import argparse
import json
import pathlib
import platform
import time

import numpy as np


def _stats(values_s: list[float]) -> dict[str, float]:
    """Median, p99, mean and max in ms."""
    if not values_s:
        return {'count': 0}
    ms = np.asarray(values_s) * 1e3
    return {'count': int(ms.size), 'median_ms': float(np.median(ms)),
            'p99_ms': float(np.percentile(ms, 99)), 'mean_ms': float(ms.mean()),
            'max_ms': float(ms.max())}


def parse(argv: list[str] | None) -> argparse.Namespace:
    """Command-line options."""
    parser = argparse.ArgumentParser(prog='paip bench-bridge', description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--objects', type=int, default=15, help='objects (1 to 15)')
    parser.add_argument('--rays', type=int, default=256, help='proximity rays')
    parser.add_argument('--seconds', type=float, default=20.0, help='sim seconds to run')
    parser.add_argument('--seed', type=int, default=1, help='scenario seed')
    parser.add_argument('--fixed-probability', type=float, default=0.1)
    parser.add_argument('--proximity-rate-hz', type=float, default=60.0)
    parser.add_argument('--tactile-rate-hz', type=float, default=120.0)
    parser.add_argument('--solver-iterations', type=int, default=50)
    parser.add_argument('--domain-id', type=int, default=101,
                        help='ROS domain of the benchmark node (keep it off others\' graphs)')
    parser.add_argument('--out', type=pathlib.Path, required=True, help='output folder')
    return parser.parse_args(argv)


def run(args: argparse.Namespace) -> dict:
    """Build the node, step it, and return the timings."""
    import rclpy
    from tqdm import tqdm

    from paip_sim_bridge.sim_bridge_node import SimBridgeNode

    params = {'object_count': args.objects, 'proximity_rays': args.rays, 'seed': args.seed,
              'fixed_probability': args.fixed_probability,
              'proximity_rate_hz': args.proximity_rate_hz,
              'tactile_rate_hz': args.tactile_rate_hz,
              'solver_iterations': args.solver_iterations, 'real_time_factor': 0.0}
    ros_args = ['--ros-args']
    for name, value in params.items():
        ros_args += ['-p', f'{name}:={value}']
    context = rclpy.Context()
    rclpy.init(args=ros_args, context=context, domain_id=args.domain_id)
    node = SimBridgeNode(context=context)
    node.timer.cancel()
    bridge = node.bridge
    steps = int(round(args.seconds * bridge.config.physics_hz))
    total, physics, proximity, tactile, publish = [], [], [], [], []
    prox_every, tact_every = node._prox_every, node._tact_every
    wall0, cpu0 = time.perf_counter(), time.process_time()
    for _ in tqdm(range(steps), desc='bench-bridge', unit='step', mininterval=1.0):
        bridge.times.proximity = bridge.times.tactile = 0.0
        start = time.perf_counter()
        node._step_and_publish()
        elapsed = time.perf_counter() - start
        total.append(elapsed)
        physics.append(bridge.times.physics)
        sensing = 0.0
        if bridge.steps % prox_every == 0:
            proximity.append(bridge.times.proximity)
            sensing += bridge.times.proximity
        if bridge.steps % tact_every == 0:
            tactile.append(bridge.times.tactile)
            sensing += bridge.times.tactile
        publish.append(elapsed - bridge.times.physics - sensing)
    wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    result = {
        'command': 'paip bench-bridge ' + ' '.join(
            f'--{k.replace("_", "-")} {v}' for k, v in vars(args).items() if k != 'out'),
        'machine': f'{platform.platform()}, {platform.processor() or platform.machine()}',
        'objects': len(bridge.scenario.objects), 'rays': bridge.skin.layout.ray_count,
        'skin_units': bridge.skin.layout.unit_count, 'physics_hz': bridge.config.physics_hz,
        'sim_seconds': steps / bridge.config.physics_hz, 'wall_seconds': wall,
        'cpu_seconds': cpu,
        'real_time_factor': steps / bridge.config.physics_hz / wall,
        'real_time_factor_cpu': steps / bridge.config.physics_hz / cpu,
        'real_time_factor_median_step': 1.0 / (bridge.config.physics_hz * float(
            np.median(total))),
        'step_total': _stats(total), 'physics': _stats(physics),
        'proximity_cast': _stats(proximity), 'contact_sensing': _stats(tactile),
        'publishing': _stats(publish),
        'max_contact_force_n': bridge.episode().max_contact_force_n,
    }
    node.close()
    node.destroy_node()
    rclpy.shutdown(context=context)
    return result


def report(result: dict) -> str:
    """Human-readable summary."""
    lines = [f"{result['command']}", f"machine: {result['machine']}",
             f"{result['objects']} objects, {result['rays']} rays on {result['skin_units']} "
             f"units, {result['physics_hz']:.0f} Hz physics, {result['sim_seconds']:.1f} sim s "
             f"in {result['wall_seconds']:.1f} wall s",
             f"real-time factor: {result['real_time_factor']:.2f}x wall, "
             f"{result['real_time_factor_cpu']:.2f}x on this process's CPU time, "
             f"{result['real_time_factor_median_step']:.2f}x from the median step"]
    for key in ('step_total', 'physics', 'proximity_cast', 'contact_sensing', 'publishing'):
        s = result[key]
        if s.get('count'):
            lines.append(f"{key:16s} median {s['median_ms']:.3f} ms  p99 {s['p99_ms']:.3f} ms  "
                         f"mean {s['mean_ms']:.3f} ms  (n={s['count']})")
    return '\n'.join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and write result.json and summary.txt into --out."""
    args = parse(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    result = run(args)
    text = report(result)
    with open(args.out / 'result.json', 'w') as handle:
        json.dump(result, handle, indent=1)
    with open(args.out / 'summary.txt', 'w') as handle:
        handle.write(text + '\n')
    print(text)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
