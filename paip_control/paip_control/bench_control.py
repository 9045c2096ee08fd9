"""Benchmark ``paip bench-control``: control-loop rate and latency with the bridge running.

Starts ``sim_bridge`` (lockstep unless --free-running; the empty cabinet unless --scenario) and
``impedance_controller`` from their installed executables in an isolated ROS domain, sends a
long rectangular loop as the plan at 50 Hz (as the planner would, so plan switching runs too)
and measures, after --warmup, for --seconds of wall time:

- control rate in sim time: the controller's cycle count over the sim time its diagnostics
  span; missed cycles: gaps of more than one physics step between the joint-state stamps the
  controller received (lockstep: a step the bridge took without our answer), and the bridge's
  own lockstep time-outs in the window;
- latency joint state in -> torque out, two ways: inside the controller (callback entry to
  the command's publish, every cycle of the run) and seen from outside (a probe node's arrival
  time of state k to that of the controller's reference stamped k, published right after the
  command: one DDS hop more, plus the probe's own scheduling on this machine);
- the tracking error the controller reports.

Writes ``bench_control.json`` (all numbers), ``latency_ms.csv`` (the probe's samples) and
``diagnostics.jsonl`` (every controller status received) into --out and prints a summary.
"""
from __future__ import annotations

import argparse
import json
import pathlib
import sys
import threading
import time

import numpy as np

LOCKSTEP_TIMEOUT = 'lockstep: no command answered'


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
    """Arrival times of joint states and of the controller's answers, keyed by sim stamp.

    The controller publishes /paip/control/reference right after each command, stamped with
    the joint state it answers, so state and answer pair up by stamp even when this probe
    drops messages under load.
    """

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.measuring = False
        self.state_wall: dict[int, float] = {}
        self.answer_wall: dict[int, float] = {}
        self.diagnostics: list[dict] = []

    @staticmethod
    def _key(stamp) -> int:
        return stamp.sec * 1_000_000_000 + stamp.nanosec

    def on_state(self, msg) -> None:
        now = time.perf_counter()
        with self.lock:
            if self.measuring:
                self.state_wall[self._key(msg.header.stamp)] = now

    def on_answer(self, msg) -> None:
        now = time.perf_counter()
        with self.lock:
            if self.measuring:
                self.answer_wall[self._key(msg.header.stamp)] = now

    def on_diagnostics(self, msg) -> None:
        for status in msg.status:
            if status.name == 'impedance_controller':
                with self.lock:
                    self.diagnostics.append({kv.key: kv.value for kv in status.values}
                                            | {'state': status.message,
                                               'measuring': self.measuring})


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
    from geometry_msgs.msg import PointStamped
    from tqdm import tqdm

    from paip_bringup.testing import RosGraph
    from paip_control.scenarios import bridge_params, scenario_path

    args.out.mkdir(parents=True, exist_ok=True)
    scenario = args.scenario or scenario_path('empty_cabinet.yaml')
    probe = _Probe()
    with reserve_domain_id() as domain:
        graph = RosGraph(domain, args.out / 'ros_log')
        try:
            bridge = graph.start_executable('paip_sim_bridge', 'sim_bridge',
                                   params=bridge_params(scenario, lockstep=not args.free_running))
            graph.start_executable('paip_control', 'impedance_controller',
                                   params={'use_sim_time': True, 'trigger': args.trigger,
                                           'latency_window_cycles': 10**6})
            graph.node.create_subscription(JointState, '/joint_states', probe.on_state, 1000)
            graph.node.create_subscription(PointStamped, '/paip/control/reference',
                                           probe.on_answer, 1000)
            graph.node.create_subscription(DiagnosticArray, '/diagnostics',
                                           probe.on_diagnostics, 100)
            plan_pub = graph.publisher(Path, '/paip/plan')
            graph.wait_for_subscribers('/paip/plan', 1, timeout=60.0)
            graph.wait_until(lambda: len(probe.diagnostics) > 0, 60.0, 'controller diagnostics')
            plan = _back_and_forth_path()
            plan_pub.publish(plan)
            warmup_end = time.perf_counter() + args.warmup
            while time.perf_counter() < warmup_end:   # a benchmark's warm-up, not a sync
                time.sleep(0.02)
                plan_pub.publish(plan)
            timeouts_before = bridge.output().count(LOCKSTEP_TIMEOUT)
            with probe.lock:
                probe.measuring = True
            start = time.perf_counter()
            with tqdm(total=int(args.seconds), unit='s', desc='bench-control') as bar:
                while (elapsed := time.perf_counter() - start) < args.seconds:
                    graph.check_processes()
                    time.sleep(0.02)           # the plan again at 50 Hz, as the planner does
                    plan_pub.publish(plan)
                    if int(elapsed) > bar.n:
                        bar.update(int(elapsed) - bar.n)
            with probe.lock:
                probe.measuring = False
            timeouts = bridge.output().count(LOCKSTEP_TIMEOUT) - timeouts_before
            time.sleep(0.5)
        finally:
            graph.close()
    return _summarise(probe, args, timeouts)


def _window(diagnostics: list[dict]) -> tuple[dict, dict]:
    """First and last controller diagnostics of the measured window."""
    inside = [d for d in diagnostics if d['measuring'] and 'stamp_s' in d]
    if len(inside) < 2:
        raise RuntimeError('fewer than two controller diagnostics in the measured window')
    return inside[0], inside[-1]


def _summarise(probe: _Probe, args: argparse.Namespace, timeouts: int) -> dict:
    first, last = _window(probe.diagnostics)
    sim_span = float(last['stamp_s']) - float(first['stamp_s'])
    cycles = int(last['cycles']) - int(first['cycles'])
    gaps = int(last['stamp_gaps']) - int(first['stamp_gaps'])
    paired = sorted(set(probe.state_wall) & set(probe.answer_wall))
    external = np.array([probe.answer_wall[k] - probe.state_wall[k] for k in paired]) * 1e3
    errors = [float(d['tracking_error_m']) for d in probe.diagnostics
              if d['measuring'] and 'tracking_error_m' in d]
    result = {
        'seconds_wall': args.seconds, 'trigger': args.trigger,
        'bridge': 'paced (real time)' if args.free_running else 'lockstep',
        'sim_time_s': sim_span, 'control_cycles': cycles,
        'control_rate_sim_hz': cycles / sim_span if sim_span > 0 else 0.0,
        'real_time_factor': sim_span / args.seconds,
        'missed_cycles': gaps,
        'bridge_lockstep_timeouts': timeouts,
        'latency_internal_ms': {'median': float(last['latency_ms_p50']),
                                'p99': float(last['latency_ms_p99']),
                                'over_cycles': int(last['cycles'])},
        'latency_external_ms': _percentiles(external),
        'probe_states_seen': len(probe.state_wall),
        'tracking_error_m': _percentiles(errors),
        'controller_states': sorted({d['state'] for d in probe.diagnostics if d['measuring']}),
    }
    np.savetxt(args.out / 'latency_ms.csv', external, fmt='%.4f', header='external_latency_ms')
    with open(args.out / 'diagnostics.jsonl', 'w') as stream:
        for entry in probe.diagnostics:
            stream.write(json.dumps(entry) + '\n')
    with open(args.out / 'bench_control.json', 'w') as stream:
        json.dump(result, stream, indent=1)
    return result


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``paip bench-control`` and the bench_control executable."""
    args = _parse(argv)
    result = run(args)
    ext, internal = result['latency_external_ms'], result['latency_internal_ms']
    print(f"control rate {result['control_rate_sim_hz']:.2f} Hz sim time over "
          f"{result['sim_time_s']:.2f} s sim (RTF {result['real_time_factor']:.2f}), missed "
          f"cycles {result['missed_cycles']}, bridge lockstep timeouts "
          f"{result['bridge_lockstep_timeouts']}")
    print(f"latency in controller: median {internal['median']:.3f} ms, p99 {internal['p99']:.3f} "
          f"ms; state->command seen outside: median {ext.get('median', float('nan')):.3f} ms, "
          f"p99 {ext.get('p99', float('nan')):.3f} ms")
    print(f"results in {args.out / 'bench_control.json'}")
    return 0


if __name__ == '__main__':
    sys.exit(main())
