"""Integration-test harness: real ROS 2 graphs, isolated per test, waited on with timeouts.

Registered as a pytest plugin by the repository's conftest.py, so every test in the workspace can
ask for the ``ros_graph`` fixture. Each test gets its own ROS_DOMAIN_ID (reserved through
``domain_coordinator``, so concurrent pytest runs on one machine never share a domain, and taken
round robin, so consecutive tests do not either), localhost-only discovery, the fast-discovery
Fast DDS profile and a temporary ROS_LOG_DIR. Nodes run either in-process on this graph's
executor or as subprocesses from their installed executables; every wait has a timeout and
fails with a message that says what was awaited and what the started processes printed.
Nothing here sleeps a fixed time to let the graph settle.
"""
from __future__ import annotations

import itertools
import os
import pathlib
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from typing import Any

import pytest
import rclpy
import yaml
from ament_index_python.packages import PackageNotFoundError, get_package_prefix
from domain_coordinator import domain_id as reserve_domain_id
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

REPO_ROOT = pathlib.Path(__file__).resolve().parents[2]
FAST_DISCOVERY_PROFILE = REPO_ROOT / 'config' / 'fastdds_fast_discovery.xml'
POLL_PERIOD_S = 0.02
STOP_TIMEOUT_S = 10.0
# a node's start-up until its subscriptions match, on a loaded machine (CI beside a
# two-worker experiment: over 20 s)
NODE_START_TIMEOUT_S = 90.0
# The next domain to try, going round 1 to 100 over the whole pytest session. domain_coordinator's
# own selector starts again at 1 for every reservation, so consecutive tests shared domain 1 and
# one test counted an endpoint of the test before it, a participant still leaving (CI,
# 2026-12-21). Taken round robin, a domain is reused only 100 tests later.
_DOMAIN_CANDIDATES = itertools.count()


def next_domain_candidate() -> int:
    """A ROS_DOMAIN_ID from 1 to 100 for domain_coordinator to try reserving."""
    return next(_DOMAIN_CANDIDATES) % 100 + 1


def processes_naming(text: str) -> list[int]:
    """PIDs whose command line contains text (a test's params files name its folder)."""
    pids = []
    for proc in pathlib.Path('/proc').iterdir():
        try:
            if proc.name.isdigit() and text in (proc / 'cmdline').read_bytes().decode(
                    errors='replace'):
                pids.append(int(proc.name))
        except OSError:
            continue        # the process ended while we looked
    return pids


def wait_while_running(predicate: Callable[[], bool], timeout_s: float, what: str,
                       process: subprocess.Popen) -> None:
    """Poll predicate until it holds; fail if process ends or timeout_s passes first.

    For a test that watches another pytest or a `paip` verb from outside, with no graph of its
    own to wait on (RosGraph.wait_until is the graph's way).
    """
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if process.poll() is not None or time.monotonic() > deadline:
            raise AssertionError(f'{what}: not within {timeout_s} s (rc {process.poll()})')
        time.sleep(POLL_PERIOD_S)


def executable_path(package: str, executable: str) -> pathlib.Path:
    """Find an installed executable the way ``ros2 run`` does: <prefix>/lib/<package>/<exe>."""
    try:
        prefix = pathlib.Path(get_package_prefix(package))
    except PackageNotFoundError:
        raise FileNotFoundError(
            f"package '{package}' is not in the ament index: is the workspace built and "
            'env.sh sourced?') from None
    path = prefix / 'lib' / package / executable
    if not os.access(path, os.X_OK):
        raise FileNotFoundError(f"no executable '{executable}' in {path.parent}")
    return path


def write_params_file(path: pathlib.Path, params: dict[str, Any],
                      node_keys: Sequence[str] = ()) -> pathlib.Path:
    """Write parameters as a --params-file YAML, so their types survive exactly.

    They go under '/**' and under every node key given: rcl lets a node-specific section of
    any params file (the graph file has them) beat a '/**' section, even a later one, so
    overrides of such a file must repeat its node keys.
    """
    keys = ['/**', *[k for k in node_keys if k != '/**']]
    text = ''.join(yaml.safe_dump({key: {'ros__parameters': params}}) for key in keys)
    path.write_text(text)  # one dump per key: rcl refuses the aliases a shared dict would get
    return path


def node_keys_of(params_file: str | os.PathLike | None) -> list[str]:
    """The top-level (node) keys of a params file."""
    if params_file is None:
        return []
    return list((yaml.safe_load(pathlib.Path(params_file).read_text()) or {}).keys())


class NodeProcess:
    """A node started as its own process; its output goes to a log file for the test to read."""

    def __init__(self, command: Sequence[str], env: dict[str, str], log_path: pathlib.Path):
        self.command = list(command)
        self.log_path = log_path
        self._log = open(log_path, 'wb')
        self.process = subprocess.Popen(
            self.command, env=env, stdout=self._log, stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL, start_new_session=True)

    @property
    def returncode(self) -> int | None:
        """Exit status, or None while the process runs."""
        return self.process.poll()

    def output(self) -> str:
        """Everything the process has printed so far."""
        return self.log_path.read_text(errors='replace')

    def send_signal(self, signum: int) -> None:
        """Signal the process (and whatever it started)."""
        if self.process.poll() is None:
            os.killpg(self.process.pid, signum)

    def wait(self, timeout: float = STOP_TIMEOUT_S) -> int:
        """Wait for the process to end; raise TimeoutError if it does not."""
        try:
            return self.process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            raise TimeoutError(
                f'{self.command[0]} did not exit within {timeout} s') from None

    def stop(self, signum: int = signal.SIGINT, timeout: float = STOP_TIMEOUT_S) -> int:
        """Stop like Ctrl-C does; kill only if the process ignores it."""
        self.send_signal(signum)
        try:
            return self.wait(timeout)
        except TimeoutError:
            self.send_signal(signal.SIGKILL)
            return self.process.wait()
        finally:
            self._log.close()

    def close(self) -> None:
        """Release the log file (the process has ended)."""
        self._log.close()


class MessageCollector:
    """Keeps every message received on one topic and lets a test wait for the ones it needs."""

    def __init__(self, graph: RosGraph, msg_type: type, topic: str, qos: Any):
        self._graph = graph
        self._condition = threading.Condition()
        self.messages: list[Any] = []
        self.topic = topic
        self.subscription = graph.node.create_subscription(msg_type, topic, self._on_message, qos)

    def _on_message(self, msg: Any) -> None:
        with self._condition:
            self.messages.append(msg)
            self._condition.notify_all()

    @property
    def latest(self) -> Any:
        """The last message received, or None."""
        with self._condition:
            return self.messages[-1] if self.messages else None

    def snapshot(self) -> list[Any]:
        """A copy of what was received so far: the list itself grows while a test reads it."""
        with self._condition:
            return list(self.messages)

    def clear(self) -> None:
        """Forget what was received so far."""
        with self._condition:
            self.messages.clear()

    def wait_for(self, count: int = 1, timeout: float = 10.0,
                 predicate: Callable[[Any], bool] | None = None) -> list[Any]:
        """Wait until ``count`` received messages satisfy ``predicate``; return those."""
        deadline = time.monotonic() + timeout
        with self._condition:
            while True:
                matching = [m for m in self.messages if predicate is None or predicate(m)]
                if len(matching) >= count:
                    return matching
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    raise TimeoutError(self._graph.describe_failure(
                        f'{count} matching message(s) on {self.topic} within {timeout} s '
                        f'(received {len(self.messages)}, {len(matching)} matching)'))
                self._condition.wait(min(remaining, 0.1))
                self._graph.check_processes()


class RosGraph:
    """One test's ROS 2 world: a domain, a probe node on a background executor, started nodes."""

    def __init__(self, domain_id: int, log_dir: pathlib.Path):
        self.domain_id = domain_id
        self.log_dir = log_dir
        log_dir.mkdir(parents=True, exist_ok=True)
        self.env = dict(os.environ)
        self.env.update(graph_environment(domain_id, log_dir))
        self.env['PYTHONUNBUFFERED'] = '1'
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        # single-threaded: the probe's callbacks only append, and rclpy's MultiThreadedExecutor
        # (4 threads) lost up to 93 % of the 240 Hz streams on an idle machine (2026-12-24:
        # 167 of 2417 odometry messages), failing test_with_bridge whenever nothing else ran
        self.executor = SingleThreadedExecutor(context=self.context)
        self.node = Node('paip_test_probe', context=self.context)
        self.executor.add_node(self.node)
        self._processes: list[NodeProcess] = []
        self._spinner = threading.Thread(target=self._spin, daemon=True)
        self._spinner.start()

    def _spin(self) -> None:
        try:
            self.executor.spin()
        except Exception:  # noqa: BLE001 - the context was shut down under the spinner
            pass

    # --- nodes ------------------------------------------------------------------------------
    def add_node(self, node: Node) -> Node:
        """Spin an in-process node (built with ``context=graph.context``) on this graph."""
        self.executor.add_node(node)
        return node

    def start_executable(self, package: str, executable: str, params: dict | None = None,
                         params_file: str | os.PathLike | None = None,
                         ros_args: Sequence[str] = (), args: Sequence[str] = ()) -> NodeProcess:
        """Start an installed executable as its own process, as ``ros2 run`` would."""
        command = [str(executable_path(package, executable)), *args]
        return self._start(command, f'{package}.{executable}', params, params_file, ros_args)

    def start_script(self, script: str | os.PathLike, params: dict | None = None,
                     ros_args: Sequence[str] = (), args: Sequence[str] = ()) -> NodeProcess:
        """Start a Python script (a test node kept under tests/) as its own process."""
        command = [sys.executable, str(script), *args]
        return self._start(command, pathlib.Path(script).stem, params, None, ros_args)

    def start_command(self, command: Sequence[str], name: str) -> NodeProcess:
        """Start any command (``paip topic echo ...``) in this graph's environment."""
        return self._start(list(command), name, None, None, (), ros=False)

    def _start(self, command: list[str], name: str, params: dict | None,
               params_file: str | os.PathLike | None, ros_args: Sequence[str],
               ros: bool = True) -> NodeProcess:
        index = len(self._processes)
        if ros:
            extra = list(ros_args)
            if params_file is not None:
                extra += ['--params-file', str(params_file)]
            if params:
                path = write_params_file(self.log_dir / f'{index}-{name}.params.yaml', params,
                                         node_keys_of(params_file))
                extra += ['--params-file', str(path)]
            if extra:
                command = command + ['--ros-args', *extra]
        process = NodeProcess(command, self.env, self.log_dir / f'{index}-{name}.log')
        self._processes.append(process)
        return process

    def check_processes(self) -> None:
        """Fail fast, with its output, if a started node died while the test waits on it."""
        for process in self._processes:
            code = process.returncode
            if code is not None and code != 0 and not getattr(process, '_reported', False):
                process._reported = True
                raise RuntimeError(
                    f'{process.command[0]} exited with status {code}:\n{process.output()[-4000:]}')

    def describe_failure(self, what: str) -> str:
        """A timeout message with the tail of every started process's output."""
        lines = [f'timed out waiting for {what}']
        for process in self._processes:
            lines.append(f'--- {" ".join(process.command[:2])} (returncode '
                         f'{process.returncode}):\n{process.output()[-2000:]}')
        return '\n'.join(lines)

    # --- topics and services ----------------------------------------------------------------
    def subscribe(self, msg_type: type, topic: str, qos: Any = 10) -> MessageCollector:
        """Collect every message on ``topic`` from now on."""
        return MessageCollector(self, msg_type, topic, qos)

    def publisher(self, msg_type: type, topic: str, qos: Any = 10):
        """A publisher on the probe node."""
        return self.node.create_publisher(msg_type, topic, qos)

    def wait_until(self, predicate: Callable[[], bool], timeout: float, what: str) -> None:
        """Poll ``predicate`` until it holds; raise TimeoutError naming ``what`` otherwise."""
        deadline = time.monotonic() + timeout
        while not predicate():
            self.check_processes()
            if time.monotonic() > deadline:
                raise TimeoutError(self.describe_failure(f'{what} within {timeout} s'))
            time.sleep(POLL_PERIOD_S)

    def publish_until(self, pub: Any, msg: Any, done: Callable[[], bool], timeout: float = 30.0,
                      what: str = 'an answer') -> None:
        """Publish ``msg`` (or ``msg()``, a fresh message each time) every 0.2 s until ``done()``.

        The graph showing a subscription does not mean its reader has matched this writer yet:
        a message sent in between is lost, and so is an answer sent before the node's
        publisher has matched the test's subscriber. Where a test must know its input
        arrived, it repeats the exchange. Repeat only what is harmless to repeat (the same
        plan, a frame that changes no count under test), or pass a callable that makes a
        fresh message each time (a later stamp: the same stamp again is refused).
        """
        deadline = time.monotonic() + timeout
        while True:
            pub.publish(msg() if callable(msg) else msg)
            try:
                self.wait_until(done, 0.2, what)
                return
            except TimeoutError:
                if time.monotonic() > deadline:
                    raise

    def stream(self, pub: Any, msg: Any, period_s: float = 0.05) -> Any:
        """Publish ``msg`` (or ``msg()``) every ``period_s`` from the probe node; the timer.

        For the inputs that are streams in the real graph (/clock, the bridge's ee_odom): a
        test that sends such a topic once races the reader's match (publish_until), a stream
        has no first message to lose. ``msg()`` may read state the test changes (where the end
        effector is now); ``timer.cancel()`` ends the stream.
        """
        return self.node.create_timer(
            period_s, lambda: pub.publish(msg() if callable(msg) else msg))

    def wait_for_subscribers(self, topic: str, count: int = 1, timeout: float = 10.0) -> None:
        """Wait until ``count`` subscriptions to ``topic`` are matched in the graph."""
        self.wait_until(lambda: self.node.count_subscribers(topic) >= count, timeout,
                        f'{count} subscriber(s) on {topic}')

    def wait_for_publishers(self, topic: str, count: int = 1, timeout: float = 10.0) -> None:
        """Wait until ``count`` publishers of ``topic`` are in the graph."""
        self.wait_until(lambda: self.node.count_publishers(topic) >= count, timeout,
                        f'{count} publisher(s) on {topic}')

    def call_service(self, srv_type: type, name: str, request: Any,
                     timeout: float = 10.0) -> Any:
        """Call a service once it is available; return its response."""
        client = self.node.create_client(srv_type, name)
        try:
            self.wait_until(lambda: client.service_is_ready(), timeout, f'service {name}')
            future = client.call_async(request)
            self.wait_until(future.done, timeout, f'a response from {name}')
            return future.result()
        finally:
            self.node.destroy_client(client)

    # --- teardown ---------------------------------------------------------------------------
    def close(self) -> None:
        """Stop every started process (Ctrl-C first), then the executor and the context."""
        for process in reversed(self._processes):
            if process.returncode is None:
                process.stop()
            process.close()
        self.executor.shutdown(timeout_sec=5.0)
        self.node.destroy_node()
        self.context.try_shutdown()
        self._spinner.join(timeout=5.0)


def odom_at(xy: Sequence[float]) -> Any:
    """An end-effector state (nav_msgs/Odometry) at world xy, as the bridge's ee_odom."""
    from nav_msgs.msg import Odometry
    msg = Odometry()
    msg.pose.pose.position.x, msg.pose.pose.position.y = float(xy[0]), float(xy[1])
    return msg


def goal_at(xy: Sequence[float]) -> Any:
    """A task target (geometry_msgs/PointStamped) at world xy."""
    from geometry_msgs.msg import PointStamped
    msg = PointStamped()
    msg.header.frame_id = 'world'
    msg.point.x, msg.point.y = float(xy[0]), float(xy[1])
    return msg


def stream_ee_and_send_goal(graph: RosGraph, odom_pub: Any, goal_pub: Any,
                            intents: MessageCollector, ee_xy: Sequence[float],
                            goal_xy: Sequence[float]) -> None:
    """Start a planner test: the end effector streamed, and the goal repeated until answered.

    The end effector is streamed at ee_xy as the bridge streams it, and the goal is repeated
    until a motion intent carries it, since one sent once just after the match can be lost
    (RosGraph.publish_until).
    """
    graph.stream(odom_pub, odom_at(ee_xy))
    graph.publish_until(goal_pub, goal_at(goal_xy), lambda: any(
        abs(m.task_target.x - goal_xy[0]) < 1e-9 and abs(m.task_target.y - goal_xy[1]) < 1e-9
        for m in intents.snapshot()), timeout=20.0, what='a motion intent for the goal')


def graph_environment(domain_id: int, log_dir: pathlib.Path) -> dict[str, str]:
    """Environment that isolates one graph: its domain, localhost discovery, fast profile, logs."""
    return {
        'ROS_DOMAIN_ID': str(domain_id),
        'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
        'FASTRTPS_DEFAULT_PROFILES_FILE': str(FAST_DISCOVERY_PROFILE),
        'ROS_LOG_DIR': str(log_dir),
    }


def pytest_configure(config: pytest.Config) -> None:
    """Take SIGTERM as Ctrl-C, as `paip`'s verbs do (cli.run_project_verb).

    The nodes a test starts run in their own sessions, so only the fixture's teardown stops
    them. A pytest ended by SIGTERM (``kill``, ``pkill -f pytest``, a job runner's time-out)
    died without it and left them running: on 2026-12-25 a sim_bridge left so kept running
    in its test's domain, and the next two runs, taking the domains in the same order, both
    failed that test (test_a_controller_stalled_past_the_time_out_is_back_in_step), which
    passed again once it was gone. As Ctrl-C, SIGTERM unwinds through the teardowns.
    """
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, signal.default_int_handler)


@pytest.fixture
def ros_graph(tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[RosGraph]:
    """A fresh, isolated ROS 2 graph for one test (see the module docstring)."""
    with reserve_domain_id(next_domain_candidate) as domain:
        for key, value in graph_environment(domain, tmp_path / 'ros_log').items():
            monkeypatch.setenv(key, value)
        graph = RosGraph(domain, tmp_path / 'ros_log')
        try:
            yield graph
        finally:
            graph.close()
