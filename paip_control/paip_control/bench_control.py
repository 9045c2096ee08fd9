"""Benchmark ``paip bench-control``: control-loop rate and latency with the bridge running.

Starts ``sim_bridge`` (lockstep, an empty cabinet unless --scenario says otherwise) and
``impedance_controller`` from their installed executables in an isolated ROS domain, sends the
controller a back-and-forth path so the arm moves the whole time, and measures for --seconds
of wall time:

- control rate in sim time: commands per second of /joint_states stamps, and in wall time;
- missed cycles: joint states that no command answered (lockstep: each state waits for one),
  and gaps in the joint-state stamps larger than one physics step;
- latency joint state in -> torque out, two ways: inside the controller (callback entry to
  publish, from its /diagnostics window) and seen from outside (a probe node's arrival time of
  state k to that of command k; includes one DDS hop and the probe's own scheduling);
- tracking error reported by the controller.

Writes ``bench_control.json`` (all numbers) and ``latency_ms.csv`` (the probe's samples) into
--out and prints a summary.
"""
from __future__ import annotations

import argparse
import json
import pathlib
import sys
import threading
import time

import numpy as np


def _parse(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog='paip bench-control', description=__doc__.split('\n')[0])
    parser.add_argument('--seconds', type=float, default=20.0, help='wall time measured, s')
    parser.add_argument('--out', type=pathlib.Path, required=True, help='output folder')
    parser.add_argument('--scenario', type=pathlib.Path, default=None,
                        help='scenario file for the bridge (default: the empty cabinet)')
    parser.add_argument('--trigger', choices=('joint_state', 'timer'), default='joint_state',
                        help="controller's trigger parameter")
    parser.add_argument('--free-running', action='store_true',
                        help='bridge paced at real time instead of lockstep')
    parser.add_argument('--warmup', type=float, default=3.0, help='wall seconds not measured')
    return parser.parse_args(argv)


def _percentiles(values: list[float] | np.ndarray) -> dict[str, float]:
    arr = np.asarray(values, dtype=float)
    if arr.size == 0:
        return {'n': 0}
    return {'n': int(arr.size), 'median': float(np.median(arr)),
            'p99': float(np.percentile(arr, 99)), 'max': float(arr.max()),
            'mean': float(arr.mean())}


class _Probe:
    """Arrival times of joint states and commands (lockstep: command k answers state k)."""

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.measuring = False
        self.state_wall: list[float] = []
        self.state_stamp: list[float] = []
        self.command_wall: list[float] = []
        self.diagnostics: list = []

    def on_state(self, msg) -> None:
        now = time.perf_counter()
        with self.lock:
            if self.measuring:
                self.state_wall.append(now)
                self.state_stamp.append(msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec)

    def on_command(self, msg) -> None:
        now = time.perf_counter()
        with self.lock:
            if self.measuring and len(self.command_wall) < len(self.state_wall):
                self.command_wall.append(now)

    def on_diagnostics(self, msg) -> None:
        for status in msg.status:
            if status.name == 'impedance_controller':
                self.diagnostics.append({kv.key: kv.value for kv in status.values}
                                        | {'state': status.message})


def _back_and_forth_path():
    """A long rectangle loop from home (about 50 s at 5 cm/s): the arm moves all the time."""
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Path
    path = Path()
    path.header.frame_id = 'world'
    points = [(0.575, 0.08), (0.575, 0.30), (0.675, 0.30), (0.675, 0.10), (0.475, 0.10),
              (0.475, 0.30), (0.675, 0.30), (0.675, 0.10), (0.475, 0.10), (0.475, 0.30)]
    for x, y in points:
        pose = PoseStamped()
        pose.header.frame_id = 'world'
        pose.pose.position.x, pose.pose.position.y = x, y
        pose.pose.orientation.w = 1.0
        path.poses.append(pose)
    return path


def run(args: argparse.Namespace) -> dict:
    """Start the two nodes, measure, stop them; return the results."""
    from diagnostic_msgs.msg import DiagnosticArray
    from domain_coordinator import domain_id as reserve_domain_id
    from nav_msgs.msg import Path
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray
    from tqdm import tqdm

    from paip_bringup.testing import RosGraph
    from paip_control.scenarios import bridge_params, scenario_path

    args.out.mkdir(parents=True, exist_ok=True)
    scenario = args.scenario or scenario_path('empty_cabinet.yaml')
    probe = _Probe()
    with reserve_domain_id() as domain:
        graph = RosGraph(domain, args.out / 'ros_log')
        try:
            graph.start_executable('paip_sim_bridge', 'sim_bridge',
                                   params=bridge_params(scenario, lockstep=not args.free_running))
            graph.start_executable('paip_control', 'impedance_controller',
                                   params={'use_sim_time': True, 'trigger': args.trigger,
                                           'plan_timeout_s': 0.0})
            graph.node.create_subscription(JointState, '/joint_states', probe.on_state, 100)
            graph.node.create_subscription(Float64MultiArray, '/paip/effort_command',
                                           probe.on_command, 100)
            graph.node.create_subscription(DiagnosticArray, '/diagnostics',
                                           probe.on_diagnostics, 100)
            plan_pub = graph.publisher(Path, '/paip/plan')
            graph.wait_for_subscribers('/paip/plan', 1, timeout=60.0)
            graph.wait_until(lambda: len(probe.diagnostics) > 0, 60.0, 'controller diagnostics')
            plan_pub.publish(_back_and_forth_path())
            time.sleep(args.warmup)   # a benchmark's warm-up, not a test's synchronisation
            with probe.lock:
                probe.measuring = True
            start = time.perf_counter()
            with tqdm(total=args.seconds, unit='s', desc='bench-control') as bar:
                while (elapsed := time.perf_counter() - start) < args.seconds:
                    graph.check_processes()
                    time.sleep(0.25)
                    bar.n = round(min(elapsed, args.seconds), 2)
                    bar.refresh()
            with probe.lock:
                probe.measuring = False
            time.sleep(0.2)
        finally:
            graph.close()
    return _summarise(probe, args)


def _summarise(probe: _Probe, args: argparse.Namespace) -> dict:
    n_states = len(probe.state_wall)
    n_commands = len(probe.command_wall)
    stamps = np.asarray(probe.state_stamp)
    sim_span = float(stamps[-1] - stamps[0]) if n_states > 1 else 0.0
    wall_span = (probe.state_wall[-1] - probe.state_wall[0]) if n_states > 1 else 0.0
    dt = np.diff(stamps) if n_states > 1 else np.zeros(0)
    external = (np.asarray(probe.command_wall) - np.asarray(probe.state_wall[:n_commands])) * 1e3
    last = probe.diagnostics[-1] if probe.diagnostics else {}
    errors = [float(d['tracking_error_m']) for d in probe.diagnostics if 'tracking_error_m' in d]
    result = {
        'seconds_wall': args.seconds, 'trigger': args.trigger,
        'bridge': 'free-running' if args.free_running else 'lockstep',
        'joint_states': n_states, 'commands': n_commands,
        'missed_cycles': max(0, n_states - n_commands - 1),
        'stamp_gaps_over_one_step': int(np.sum(dt > 1.5 / 240.0)),
        'sim_time_s': sim_span,
        'control_rate_sim_hz': (n_commands - 1) / sim_span if sim_span > 0 else 0.0,
        'control_rate_wall_hz': (n_commands - 1) / wall_span if wall_span > 0 else 0.0,
        'real_time_factor': sim_span / wall_span if wall_span > 0 else 0.0,
        'latency_external_ms': _percentiles(external),
        'latency_internal_ms': {'median': float(last.get('latency_ms_p50', 'nan')),
                                'p99': float(last.get('latency_ms_p99', 'nan')),
                                'window_cycles': 2000},
        'tracking_error_m': _percentiles(errors),
        'controller_states': sorted({d['state'] for d in probe.diagnostics}),
    }
    np.savetxt(args.out / 'latency_ms.csv', external, fmt='%.4f', header='external_latency_ms')
    with open(args.out / 'bench_control.json', 'w') as stream:
        json.dump(result, stream, indent=1)
    return result


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``paip bench-control`` and the bench_control executable."""
    args = _parse(argv)
    result = run(args)
    ext, internal = result['latency_external_ms'], result['latency_internal_ms']
    print(f"control rate {result['control_rate_sim_hz']:.2f} Hz sim time "
          f"({result['control_rate_wall_hz']:.1f} Hz wall, RTF {result['real_time_factor']:.2f}),"
          f" missed cycles {result['missed_cycles']}, stamp gaps "
          f"{result['stamp_gaps_over_one_step']}")
    print(f"latency in controller: median {internal['median']:.3f} ms, p99 {internal['p99']:.3f} "
          f"ms; state->command seen outside: median {ext.get('median', float('nan')):.3f} ms, "
          f"p99 {ext.get('p99', float('nan')):.3f} ms")
    print(f"results in {args.out / 'bench_control.json'}")
    return 0


if __name__ == '__main__':
    sys.exit(main())
