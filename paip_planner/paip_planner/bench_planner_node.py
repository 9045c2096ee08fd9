"""Replan rate (sim time) and cost-map-to-plan latency of the running interactive_planner.

Starts the installed node on an isolated graph (the test harness's RosGraph, its own domain),
publishes /clock at 240 Hz (as the bridge: one per physics step) at real-time factor 1, the end
effector, a goal, and every ``--switch-s`` a cost map that alternates between two walls whose
gaps lie on opposite sides. Latency is the wall time from publishing a map to receiving the
first plan that passes that map's gap (exactly clear on it and not on the other); the rate is
the node's own replan_rate_hz (replans per sim second). Targets: >= 49 Hz, <= 40 ms.
"""
from __future__ import annotations

import argparse
import json
import pathlib
import tempfile
import threading
import time

import numpy as np

ORIGIN = np.array([0.30, 0.05])
RES = 0.0055
N = 100


def wall_map(gap_at_top: bool) -> np.ndarray:
    """Inoperable wall at column 50 with a free gap at the top or the bottom."""
    grid = np.zeros((N, N), dtype=np.int16)
    grid[:, 50] = 100
    if gap_at_top:
        grid[85:95, 50] = 0
    else:
        grid[5:15, 50] = 0
    return grid


def main(argv: list[str] | None = None) -> int:
    """``paip bench-planner-node``."""
    parser = argparse.ArgumentParser(prog='bench-planner-node',
                                     description=__doc__.split('\n')[0])
    parser.add_argument('--duration-s', type=float, default=12.0, help='wall seconds measured')
    parser.add_argument('--switch-s', type=float, default=0.4, help='wall s between map changes')
    parser.add_argument('--out', type=pathlib.Path, default=pathlib.Path('out/bench_planner_node'))
    args = parser.parse_args(argv)
    from domain_coordinator import domain_id
    from geometry_msgs.msg import PointStamped
    from nav_msgs.msg import OccupancyGrid, Odometry, Path
    from paip_msgs.msg import PlannerStats
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock
    from tqdm import tqdm

    from paip_bringup.ros_messages import occupancy_grid_msg
    from paip_bringup.testing import RosGraph
    from paip_planner import grid_geometry as gg
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    maps = {True: wall_map(True), False: wall_map(False)}
    grids = {k: v / 100.0 for k, v in maps.items()}
    messages = {k: occupancy_grid_msg(v.astype(np.int8), ORIGIN, RES) for k, v in maps.items()}
    args.out.mkdir(parents=True, exist_ok=True)
    with domain_id() as domain, tempfile.TemporaryDirectory() as logs:
        graph = RosGraph(domain, pathlib.Path(logs))
        try:
            clock_pub = graph.publisher(Clock, '/clock', 10)
            t_wall0 = time.monotonic()

            clock_stop = threading.Event()

            def publish_clock():
                """As the bridge: one /clock per 1/240 s step, from its own thread.

                A 240 Hz timer on the probe's executor reached only about 15 Hz once the
                planner's plans were coming in (measured), and a coarse /clock caps every
                sim-time timer of the node under test: the bench then measured its own clock.
                """
                period, tick = 1.0 / 240.0, 0
                while not clock_stop.is_set():
                    ns = int((time.monotonic() - t_wall0) * 1e9)
                    msg = Clock()
                    msg.clock.sec, msg.clock.nanosec = divmod(ns, 1_000_000_000)
                    clock_pub.publish(msg)
                    tick += 1
                    clock_stop.wait(max(0.0, t_wall0 + tick * period - time.monotonic()))
            clock_thread = threading.Thread(target=publish_clock, daemon=True)
            clock_thread.start()
            state = {'sent': None, 'top': None, 'latencies': []}
            lock = threading.Lock()

            def on_plan(msg: Path) -> None:
                received = time.monotonic()
                with lock:
                    if state['sent'] is None or len(msg.poses) < 2:
                        return
                    cells = (np.array([[p.pose.position.x, p.pose.position.y]
                                       for p in msg.poses]) - ORIGIN) / RES
                    top = state['top']
                    if gg.path_is_clear(grids[top], cells) and not gg.path_is_clear(
                            grids[not top], cells):
                        state['latencies'].append(received - state['sent'])
                        state['sent'] = None
            graph.node.create_subscription(Path, '/paip/plan', on_plan, 10)
            stats = graph.subscribe(PlannerStats, '/paip/planner/stats')
            map_pub = graph.publisher(OccupancyGrid, '/paip/cost_map', latched)
            odom_pub = graph.publisher(Odometry, '/paip/ee_odom')
            goal_pub = graph.publisher(PointStamped, '/paip/goal')
            # the synthetic walls span the whole map, start and goal lie 2 cm from the side
            # walls: the arm reach layer would forbid both and leave nothing to measure
            graph.start_executable('paip_planner', 'interactive_planner',
                                   params={'use_sim_time': True, 'arm_reach_layer': False})
            for topic in ('/paip/cost_map', '/paip/ee_odom', '/paip/goal'):
                graph.wait_for_subscribers(topic, timeout=30.0)
            odom = Odometry()
            odom.pose.pose.position.x, odom.pose.pose.position.y = ORIGIN + np.array(
                [10.5, 50.5]) * RES
            goal = PointStamped()
            goal.header.frame_id = 'world'
            goal.point.x, goal.point.y = ORIGIN + np.array([90.5, 50.5]) * RES
            top = True
            end = time.monotonic() + args.duration_s
            steps = int(args.duration_s / args.switch_s)
            with tqdm(total=steps, desc='bench-planner-node') as bar:
                while time.monotonic() < end:
                    odom_pub.publish(odom)
                    goal_pub.publish(goal)
                    with lock:
                        state['top'], state['sent'] = top, time.monotonic()
                    map_pub.publish(messages[top])
                    time.sleep(args.switch_s)  # pacing of the load generator, not a wait
                    top = not top
                    bar.update(1)
            received = stats.snapshot()
            rates = [m.replan_rate_hz for m in received[len(received) // 4:]]
            solve = [m.solve_time_s for m in received]
            exact = sum(m.exact for m in received)
        finally:
            clock_stop.set()
            clock_thread.join(timeout=1.0)
            graph.close()
    lat = np.array(state['latencies']) * 1e3
    switches = int(args.duration_s / args.switch_s)
    result = {'map_switches': switches, 'latencies_measured': int(len(lat)),
              'latency_median_ms': float(np.median(lat)) if len(lat) else None,
              'latency_p99_ms': float(np.percentile(lat, 99)) if len(lat) else None,
              'latency_max_ms': float(lat.max()) if len(lat) else None,
              'replan_rate_median_hz': float(np.median(rates)) if rates else None,
              'replan_rate_p1_hz': float(np.percentile(rates, 1)) if rates else None,
              'replan_solve_median_ms': 1e3 * float(np.median(solve)) if solve else None,
              'replan_solve_p99_ms': 1e3 * float(np.percentile(solve, 99)) if solve else None,
              'replans': len(stats.messages), 'exact_replans': int(exact)}
    (args.out / 'result.json').write_text(json.dumps(result, indent=2) + '\n')
    print(json.dumps(result, indent=2))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
