"""``paip``: the ros2 command-line verbs this project needs, and the project's own verbs.

ros2cli cannot be installed from PyPI, so users of the pip set-up get ``paip run``, ``paip topic
list|echo|hz|info`` and ``paip node list``, which behave like their ros2 namesakes. Project
verbs (benchmarks, experiments, training) are registered by each package in the ament index
under the resource type ``paip_verbs``: a file per package with one line per verb,
``<verb> <module>:<function> <help>``, so packages add verbs without touching this file.
"""
from __future__ import annotations

import argparse
import importlib
import os
import signal
import statistics
import sys
import time
from collections.abc import Callable

VERB_RESOURCE = 'paip_verbs'
EXIT_INTERRUPTED = 130   # 128 + SIGINT, as a shell reports Ctrl-C


# --- project verbs ---------------------------------------------------------------------------
def project_verbs() -> dict[str, tuple[str, str]]:
    """Map each registered verb to (module:function, help) from the ament index."""
    from ament_index_python.resources import get_resource, get_resources

    verbs: dict[str, tuple[str, str]] = {}
    for package in sorted(get_resources(VERB_RESOURCE)):
        content, _ = get_resource(VERB_RESOURCE, package)
        for line in content.splitlines():
            line = line.strip()
            if not line or line.startswith('#'):
                continue
            verb, target, *help_words = line.split()
            verbs[verb] = (target, ' '.join(help_words))
    return verbs


def run_project_verb(target: str, argv: list[str]) -> int:
    """Import ``module:function`` and call it with the remaining arguments.

    SIGTERM is taken as Ctrl-C, so a verb stopped by a job runner or ``kill`` cleans up as it
    does on Ctrl-C: `paip graph` and `paip experiment` stop the node processes they started,
    which run in their own sessions and would otherwise be left running.
    """
    module_name, function_name = target.split(':')
    function: Callable[[list[str]], int] = getattr(
        importlib.import_module(module_name), function_name)
    signal.signal(signal.SIGTERM, signal.default_int_handler)
    try:
        return int(function(argv) or 0)
    except KeyboardInterrupt:
        print('paip: interrupted', file=sys.stderr)
        return EXIT_INTERRUPTED


# --- run -------------------------------------------------------------------------------------
def cmd_run(args: argparse.Namespace) -> int:
    """Replace this process with an installed executable, as ``ros2 run`` does."""
    from paip_bringup.testing import executable_path

    try:
        path = executable_path(args.package, args.executable)
    except FileNotFoundError as error:
        print(f'paip run: {error}', file=sys.stderr)
        return 1
    os.execv(str(path), [str(path), *args.argv])
    return 0  # not reached


# --- graph introspection ---------------------------------------------------------------------
class GraphProbe:
    """A short-lived node that looks at the graph, like the ros2 CLI's direct (no daemon) mode."""

    def __init__(self, spin_time_s: float):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        rclpy.init(args=None)
        self.node = rclpy.create_node(f'paip_cli_{os.getpid()}', start_parameter_services=False)
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        self.spin_for(spin_time_s)

    def spin_for(self, seconds: float) -> None:
        """Let discovery (and callbacks) run for a while."""
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=min(0.05, max(0.0, deadline - time.monotonic())))

    def topic_types(self) -> dict[str, list[str]]:
        """Topic name to type names, as the graph currently knows them."""
        return dict(self.node.get_topic_names_and_types())

    def close(self) -> None:
        """Destroy the node and shut rclpy down."""
        import rclpy

        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown()


def resolve_topic_type(probe: GraphProbe, topic: str, type_name: str | None,
                       timeout_s: float) -> type:
    """The message class for ``topic``: given explicitly, or discovered from its publishers."""
    from paip_bringup.message_text import message_class

    if type_name:
        return message_class(type_name)
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        types = probe.topic_types().get(topic)
        if types:
            return message_class(types[0])
        probe.spin_for(0.1)
    raise ValueError(f"could not determine the type of '{topic}' (no publisher seen in "
                     f'{timeout_s} s); pass it as the second argument')


def matching_qos(probe: GraphProbe, topic: str):
    """A QoS that connects to every current publisher, as ``ros2 topic echo`` chooses it."""
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    infos = probe.node.get_publishers_info_by_topic(topic)
    qos = QoSProfile(depth=10)
    if infos and all(i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for i in infos):
        qos.durability = DurabilityPolicy.TRANSIENT_LOCAL
    if any(i.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT for i in infos):
        qos.reliability = ReliabilityPolicy.BEST_EFFORT
    return qos


def with_probe(spin_time_s: float, body: Callable[[GraphProbe], int]) -> int:
    """Run ``body`` with a graph probe; Ctrl-C ends it quietly."""
    from rclpy.executors import ExternalShutdownException

    probe = GraphProbe(spin_time_s)
    try:
        return body(probe)
    except (KeyboardInterrupt, ExternalShutdownException):
        return 0
    except ValueError as error:
        print(f'paip: {error}', file=sys.stderr)
        return 1
    finally:
        probe.close()


def cmd_topic_list(args: argparse.Namespace) -> int:
    """Print every topic of the graph (with types when asked)."""
    def body(probe: GraphProbe) -> int:
        for name, types in sorted(probe.topic_types().items()):
            print(f'{name} [{", ".join(types)}]' if args.show_types else name)
        return 0
    return with_probe(args.spin_time, body)


def cmd_node_list(args: argparse.Namespace) -> int:
    """Print every node of the graph."""
    def body(probe: GraphProbe) -> int:
        own = probe.node.get_name()
        names = probe.node.get_node_names_and_namespaces()
        for name, namespace in sorted(names, key=lambda n: (n[1], n[0])):
            if name != own:
                print(f'{namespace.rstrip("/")}/{name}')
        return 0
    return with_probe(args.spin_time, body)


def cmd_topic_info(args: argparse.Namespace) -> int:
    """Print a topic's type and its publisher and subscription counts."""
    def body(probe: GraphProbe) -> int:
        types = probe.topic_types().get(args.topic)
        if not types:
            raise ValueError(f"unknown topic '{args.topic}'")
        print(f'Type: {", ".join(types)}')
        print(f'Publisher count: {probe.node.count_publishers(args.topic)}')
        print(f'Subscription count: {probe.node.count_subscribers(args.topic)}')
        return 0
    return with_probe(args.spin_time, body)


def cmd_topic_echo(args: argparse.Namespace) -> int:
    """Print messages of a topic as YAML, separated by '---'."""
    from paip_bringup.message_text import select_field, to_yaml

    def body(probe: GraphProbe) -> int:
        msg_type = resolve_topic_type(probe, args.topic, args.type, args.timeout)
        received = []

        def on_message(msg) -> None:
            value = select_field(msg, args.field) if args.field else msg
            sys.stdout.write(to_yaml(value, args.no_arr) + '---\n')
            sys.stdout.flush()
            received.append(True)

        probe.node.create_subscription(msg_type, args.topic, on_message,
                                       matching_qos(probe, args.topic))
        while not (args.once and received):
            probe.executor.spin_once(timeout_sec=0.1)
        return 0
    return with_probe(args.spin_time, body)


def rate_report(stamps: list[float]) -> str:
    """The lines ``ros2 topic hz`` prints for a window of receive times."""
    periods = [b - a for a, b in zip(stamps, stamps[1:])]
    mean = statistics.fmean(periods)
    std = statistics.pstdev(periods)
    return (f'average rate: {1.0 / mean:.3f}\n\tmin: {min(periods):.3f}s max: '
            f'{max(periods):.3f}s std dev: {std:.5f}s window: {len(stamps)}')


def cmd_topic_hz(args: argparse.Namespace) -> int:
    """Print the receive rate of a topic once a second (wall clock)."""
    def body(probe: GraphProbe) -> int:
        msg_type = resolve_topic_type(probe, args.topic, args.type, args.timeout)
        stamps: list[float] = []
        probe.node.create_subscription(
            msg_type, args.topic, lambda _msg: stamps.append(time.monotonic()),
            matching_qos(probe, args.topic))
        start = time.monotonic()
        next_report = start + 1.0
        while args.duration is None or time.monotonic() - start < args.duration:
            probe.executor.spin_once(timeout_sec=0.01)
            if time.monotonic() >= next_report:
                next_report += 1.0
                window = stamps[-args.window:]
                print(rate_report(window) if len(window) > 2 else 'no new messages',
                      flush=True)
        return 0
    return with_probe(args.spin_time, body)


# --- argument parsing ------------------------------------------------------------------------
def build_parser(verbs: dict[str, tuple[str, str]]) -> argparse.ArgumentParser:
    """The whole command line: ros2-like verbs and the registered project verbs."""
    parser = argparse.ArgumentParser(
        prog='paip', description='PaiP command line: ros2-like tools and project verbs.')
    sub = parser.add_subparsers(dest='verb', required=True, metavar='VERB')

    run = sub.add_parser('run', help='run an installed executable (like ros2 run)')
    run.add_argument('package')
    run.add_argument('executable')
    run.add_argument('argv', nargs=argparse.REMAINDER, help='arguments, e.g. --ros-args ...')
    run.set_defaults(func=cmd_run)

    topic = sub.add_parser('topic', help='inspect topics (like ros2 topic)')
    topic_sub = topic.add_subparsers(dest='topic_verb', required=True)
    for name, func, helptext in (('list', cmd_topic_list, 'list topics'),
                                 ('echo', cmd_topic_echo, 'print messages'),
                                 ('hz', cmd_topic_hz, 'print the receive rate'),
                                 ('info', cmd_topic_info, 'type and endpoint counts')):
        p = topic_sub.add_parser(name, help=helptext)
        p.add_argument('--spin-time', type=float, default=0.5,
                       help='seconds to wait for discovery first (default 0.5)')
        p.set_defaults(func=func)
        if name == 'list':
            p.add_argument('-t', '--show-types', action='store_true')
            continue
        p.add_argument('topic')
        if name == 'info':
            continue
        p.add_argument('type', nargs='?', help='message type, e.g. paip_msgs/msg/ObjectArray')
        p.add_argument('--timeout', type=float, default=10.0,
                       help='seconds to wait for a publisher to learn the type')
        if name == 'echo':
            p.add_argument('--once', action='store_true', help='print one message and exit')
            p.add_argument('--field', help='print only this field, e.g. header.stamp')
            p.add_argument('--no-arr', action='store_true', help='do not print arrays')
        else:
            p.add_argument('--window', type=int, default=10000, help='messages per estimate')
            p.add_argument('--duration', type=float, help='stop after this many seconds')

    node = sub.add_parser('node', help='inspect nodes (like ros2 node)')
    node_sub = node.add_subparsers(dest='node_verb', required=True)
    p = node_sub.add_parser('list', help='list nodes')
    p.add_argument('--spin-time', type=float, default=0.5,
                   help='seconds to wait for discovery first (default 0.5; node names arrive '
                        'after topics, so raise it on a loaded machine)')
    p.set_defaults(func=cmd_node_list)

    for verb, (target, helptext) in sorted(verbs.items()):
        p = sub.add_parser(verb, help=helptext, add_help=False)
        p.set_defaults(target=target)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``paip``."""
    argv = list(sys.argv[1:] if argv is None else argv)
    verbs = project_verbs()
    if argv and argv[0] in verbs:
        return run_project_verb(verbs[argv[0]][0], argv[1:])
    args = build_parser(verbs).parse_args(argv)
    return args.func(args)


if __name__ == '__main__':
    sys.exit(main())
