"""The whole PaiP graph: which nodes make the closed loop, and two ways to run them.

``separate processes`` is how a user runs the loop with ``ros2 run``: each node from its
installed executable, all reading one parameter file. ``composed`` puts the same node classes in
one process on one executor, for tests and quick runs. The episode supervisor ends the run: when
it exits (or shuts the composed process down), the runner stops everything else with Ctrl-C.
"""
from __future__ import annotations

import importlib
import os
import pathlib
import signal
import subprocess
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass

import yaml
from ament_index_python.packages import get_package_share_directory


@dataclass(frozen=True)
class GraphNode:
    """One node of the loop: where its executable is, and its class for composition."""

    package: str
    executable: str
    node_class: str  # 'module:Class', constructible with no arguments

    @property
    def name(self) -> str:
        """Node name = executable name in this project."""
        return self.executable


PAIP_PLANNER = GraphNode('paip_planner', 'interactive_planner',
                         'paip_planner.interactive_planner_node:InteractivePlannerNode')
BASELINE_PLANNER = GraphNode('paip_bringup', 'baseline_planner',
                             'paip_bringup.baselines.baseline_planner_node:BaselinePlannerNode')
LOOP = (
    GraphNode('paip_sim_bridge', 'sim_bridge', 'paip_sim_bridge.sim_bridge_node:SimBridgeNode'),
    GraphNode('paip_perception', 'tactile_estimator',
              'paip_perception.tactile_estimator_node:TactileEstimatorNode'),
    GraphNode('paip_mapping', 'cost_map', 'paip_mapping.cost_map_node:CostMapNode'),
    PAIP_PLANNER,
    GraphNode('paip_control', 'impedance_controller',
              'paip_control.impedance_controller_node:ImpedanceControllerNode'),
    GraphNode('paip_bringup', 'episode_supervisor',
              'paip_bringup.episode_supervisor_node:EpisodeSupervisor'),
)
PLANNERS = ('paip', 'model', 'simulation')


def graph_nodes(planner: str = 'paip') -> tuple[GraphNode, ...]:
    """The loop with the chosen planner: PaiP's, or a baseline of Fig. 7."""
    if planner not in PLANNERS:
        raise ValueError(f"planner must be one of {PLANNERS}, not '{planner}'")
    if planner == 'paip':
        return LOOP
    return tuple(BASELINE_PLANNER if n is PAIP_PLANNER else n for n in LOOP)


def default_params_file() -> pathlib.Path:
    """The whole graph's parameters, installed with paip_bringup."""
    share = pathlib.Path(get_package_share_directory('paip_bringup'))
    return share / 'config' / 'paip_bringup.yaml'


def package_defaults(node: GraphNode) -> dict:
    """The node's own package parameter file (its '/**' section), or nothing."""
    if node.package == 'paip_bringup':
        return {}
    path = pathlib.Path(get_package_share_directory(node.package)) / 'config' / \
        f'{node.package}.yaml'
    if not path.exists():
        return {}
    return (yaml.safe_load(path.read_text()) or {}).get('/**', {}).get('ros__parameters', {})


def effective_params(nodes: Sequence[GraphNode], graph_file: pathlib.Path,
                     overrides: dict[str, dict]) -> dict:
    """One parameter file for the whole run, by node name.

    Layers, later winning: each package's own config (its defaults, given to that package's
    node only, since several packages use the same parameter names for different things), the
    graph file (a '/**' section for every node, then per-node sections), the run's overrides.
    """
    graph = yaml.safe_load(graph_file.read_text()) or {}
    common = graph.get('/**', {}).get('ros__parameters', {})
    params = {}
    for node in nodes:
        merged = {**package_defaults(node), **common,
                  **graph.get(node.name, {}).get('ros__parameters', {}),
                  **overrides.get(node.name, {})}
        params[node.name] = {'ros__parameters': merged}
    return params


def write_params(path: pathlib.Path, params: dict) -> pathlib.Path:
    """Write a parameter file (kept beside the results: the run can be repeated from it)."""
    path.write_text(yaml.dump(params, Dumper=_NoAliasDumper, sort_keys=False))
    return path


class _NoAliasDumper(yaml.SafeDumper):
    """rcl's parameter-file parser refuses YAML aliases; write shared values out each time."""

    def ignore_aliases(self, data) -> bool:
        return True


def ros_args(params_files: Sequence[pathlib.Path]) -> list[str]:
    """``--ros-args --params-file ...`` for every file, later files overriding earlier ones."""
    args = ['--ros-args']
    for path in params_files:
        args += ['--params-file', str(path)]
    return args


class EpisodeStopped(Exception):
    """The episode was stopped from outside (``stop`` set) before its supervisor ended it."""


def run_separate(nodes: Sequence[GraphNode], params_files: Sequence[pathlib.Path],
                 log_dir: pathlib.Path, env: dict[str, str] | None = None,
                 wall_timeout_s: float = 3600.0,
                 stop: threading.Event | None = None) -> int:
    """Start each node as its own process; wait for the supervisor; stop the rest (Ctrl-C).

    Each node runs in its own session, so a signal to this process does not reach them: they
    are stopped here, on the way out, whatever ended the wait (the supervisor, a crash, ``stop``
    set by another thread, or Ctrl-C / SIGTERM in this one).
    """
    from paip_bringup.testing import executable_path

    log_dir.mkdir(parents=True, exist_ok=True)
    processes: dict[str, subprocess.Popen] = {}
    logs = []
    try:
        for node in nodes:
            log = open(log_dir / f'{node.name}.log', 'wb')
            logs.append(log)
            command = [str(executable_path(node.package, node.executable)),
                       *ros_args(params_files)]
            processes[node.name] = subprocess.Popen(
                command, env=env, stdout=log, stderr=subprocess.STDOUT,
                stdin=subprocess.DEVNULL, start_new_session=True)
        return _wait_for_supervisor(processes, wall_timeout_s, stop)
    finally:
        _stop_all(list(processes.values()))
        for log in logs:
            log.close()


def _wait_for_supervisor(processes: dict[str, subprocess.Popen], timeout_s: float,
                         stop: threading.Event | None = None) -> int:
    deadline = time.monotonic() + timeout_s
    supervisor = processes['episode_supervisor']
    while time.monotonic() < deadline:
        if stop is not None and stop.is_set():
            raise EpisodeStopped('stopped before the episode ended')
        code = supervisor.poll()
        if code is not None:
            return code
        crashed = [n for n, p in processes.items() if p.poll() not in (None, 0)]
        if crashed:
            raise RuntimeError(f'node(s) {", ".join(crashed)} exited early; see their logs')
        time.sleep(0.2)  # polling a child process, not waiting for the graph
    raise TimeoutError(f'the episode did not end within {timeout_s} s wall time')


def _stop_all(processes: list[subprocess.Popen], timeout_s: float = 10.0) -> None:
    """Ctrl-C to every node at once (as ros2 launch does), SIGKILL to those still up later.

    Why at once: stopped one by one in start order, the bridge went first and the controller,
    waiting its turn behind perception and mapping, warned at the end of every episode that
    joint states had stopped; and the six shutdowns took their sum instead of their maximum.
    """
    running = [p for p in processes if p.poll() is None]
    for process in running:
        _signal_group(process, signal.SIGINT)
    deadline = time.monotonic() + timeout_s
    for process in running:
        try:
            process.wait(timeout=max(0.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            _signal_group(process, signal.SIGKILL)
            process.wait()


def _signal_group(process: subprocess.Popen, signum: int) -> None:
    try:
        os.killpg(process.pid, signum)
    except ProcessLookupError:
        pass   # it ended between the poll and the signal


def run_composed(nodes: Sequence[GraphNode], params_files: Sequence[pathlib.Path]) -> int:
    """Run every node in this process on one single-threaded executor until the episode ends.

    Single-threaded because it is six times faster here: a 6-object E3 cabinet (seed 0, lockstep)
    took 13.6 and 13.9 s of wall time for 13.4 to 13.7 s of sim time on it, and 81.9 and 89.1 s
    on rclpy's MultiThreadedExecutor (8 threads), which also left a "publisher's context is
    invalid" exception at exit; both missed no skin frame (2026-12-24, the 2-core machine). The
    nodes' callbacks never block (the planners' Reach goals are coroutines, their planning runs
    in their own worker threads), so one thread serves them all.
    """
    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

    rclpy.init(args=['paip_graph', *ros_args(params_files)])
    instances = []
    try:
        executor = SingleThreadedExecutor()
        for node in nodes:
            module_name, class_name = node.node_class.split(':')
            cls = getattr(importlib.import_module(module_name), class_name)
            instance = cls()
            instances.append(instance)
            executor.add_node(instance)
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:
        if rclpy.ok():
            raise
        # The supervisor shut the context down while an executor thread was waiting on it:
        # that is how a composed episode ends, not a failure.
    finally:
        for instance in reversed(instances):
            close = getattr(instance, 'close', None)
            if callable(close):
                close()
            instance.destroy_node()
        rclpy.try_shutdown()
    return 0
