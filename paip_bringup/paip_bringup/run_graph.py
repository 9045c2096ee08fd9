"""``paip graph``: run one episode of the closed loop, as separate processes or composed.

The graph parameter file (paip_bringup/config/paip_bringup.yaml) says how the loop is set up;
the command-line options add the run's own choices (scenario, planner, budget, output). Both,
over each package's defaults, become one parameter file written beside the results
(``params.yaml``), which every node reads, so that the run can be repeated exactly.

The graph joins the shell's ROS domain (``ROS_DOMAIN_ID``), as ``ros2 run`` would, so that
``ros2 topic echo`` from the same shell sees it. Two episodes at once therefore need two
domains (``ROS_DOMAIN_ID=61 paip graph ...``): in one, each graph reads the other's clock and
topics (measured: "sim time went back" and a stalled lockstep). ``paip experiment`` gives
every episode its own domain.
"""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import sys
import threading
from collections.abc import Sequence

from paip_bringup.graph import (
    PLANNERS,
    default_params_file,
    effective_params,
    graph_nodes,
    run_composed,
    run_separate,
    write_params,
)

SCENARIO_FLAGS = (('seed', int), ('object_count', int), ('fixed_probability', float),
                  ('inoperable_probability', float), ('target_count', int),
                  ('target_placement', str), ('fill_ratio', float))


def existing_file(text: str) -> pathlib.Path:
    """A file that must exist (an argparse type): a clear exit 2, not a traceback later."""
    path = pathlib.Path(text)
    if not path.is_file():
        raise argparse.ArgumentTypeError(f'no such file: {text}')
    return path


def add_episode_arguments(parser: argparse.ArgumentParser) -> None:
    """Options shared by ``paip graph``, ``paip demo`` and ``paip experiment``."""
    parser.add_argument('--planner', choices=PLANNERS, default='paip',
                        help='PaiP, or a baseline of Fig. 7 (model-based APF, simulation-based)')
    parser.add_argument('--params-file', type=existing_file, default=None,
                        help='graph parameters (default: the installed paip_bringup.yaml)')
    parser.add_argument('--budget', type=float, default=None, help='sim-time budget, s')
    parser.add_argument('--mode', choices=('paced', 'lockstep'), default=None,
                        help='bridge stepping: paced at --real-time-factor, or lockstep with '
                        'the controller (each step waits for its torques)')
    parser.add_argument('--real-time-factor', type=float, default=None,
                        help='paced mode: sim seconds per wall second (1 = real time, 0 = as '
                        'fast as possible)')
    parser.add_argument('--gui', action='store_true', help="show PyBullet's window")


def add_record_arguments(parser: argparse.ArgumentParser) -> None:
    """``--record`` and ``--record-proximity``, for ``paip graph`` and ``paip experiment``."""
    parser.add_argument('--record', action='store_true',
                        help="record a rosbag2 bag (mcap) in each episode's folder")
    parser.add_argument('--record-proximity', action='store_true',
                        help='record, with the e-skin rays too, to rebuild the memory pool '
                        'from the bag (scripts/perception_of_bag.py)')


def records(args: argparse.Namespace) -> bool:
    """Whether the episode is recorded (--record-proximity implies --record)."""
    return bool(args.record or args.record_proximity)


def episode_overrides(args: argparse.Namespace, out: pathlib.Path, record: bool,
                      scenario: dict | None = None) -> dict[str, dict]:
    """Per-node parameter overrides for one episode."""
    supervisor = {'result_file': str(out / 'episode.json')}
    if record:
        supervisor['bag_path'] = str(out / 'bag')
        # `paip graph` and `paip experiment` have the flag; the demo records without the rays
        supervisor['record_proximity'] = bool(getattr(args, 'record_proximity', False))
    if args.budget is not None:
        supervisor['episode_budget_s'] = float(args.budget)
    bridge = dict(scenario or {})
    if args.gui:
        bridge['gui'] = True
    if args.real_time_factor is not None:
        bridge['real_time_factor'] = float(args.real_time_factor)
    if args.mode is not None:
        bridge['mode'] = args.mode
    overrides = {'episode_supervisor': supervisor}
    if args.planner != 'paip':
        overrides['baseline_planner'] = {'method': args.planner}
    if bridge:
        overrides['sim_bridge'] = bridge
    return overrides


def run_episode(args: argparse.Namespace, out: pathlib.Path, record: bool,
                scenario: dict | None = None, composed: bool = False,
                env: dict[str, str] | None = None,
                stop: threading.Event | None = None) -> dict:
    """Run one episode into ``out``; return its summary (episode.json).

    ``stop`` (separate processes only): set by another thread, it ends the episode early and
    raises graph.EpisodeStopped, the nodes stopped.
    """
    out.mkdir(parents=True, exist_ok=True)
    nodes = graph_nodes(args.planner)
    params = effective_params(nodes, args.params_file or default_params_file(),
                              episode_overrides(args, out, record, scenario))
    params_files: Sequence[pathlib.Path] = (write_params(out / 'params.yaml', params),)
    if composed:
        run_composed(nodes, params_files)
    else:
        run_separate(nodes, params_files, out / 'logs', env=env, stop=stop)
    result = out / 'episode.json'
    if not result.exists():
        raise RuntimeError(f'the episode wrote no result; see {out / "logs"}')
    return json.loads(result.read_text())


def scenario_from_args(args: argparse.Namespace) -> dict:
    """Bridge scenario parameters given on the command line."""
    scenario = {name: kind(getattr(args, name)) for name, kind in SCENARIO_FLAGS
                if getattr(args, name) is not None}
    if args.scenario_file:
        scenario['scenario_file'] = str(pathlib.Path(args.scenario_file).resolve())
    return scenario


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``paip graph`` / ``run_graph``."""
    parser = argparse.ArgumentParser(
        prog='paip graph', description=__doc__.splitlines()[0],
        epilog='Runs in the ROS_DOMAIN_ID of the environment: two at once need two domains.')
    add_episode_arguments(parser)
    parser.add_argument('--composed', action='store_true',
                        help='all nodes in this process on one executor')
    add_record_arguments(parser)
    parser.add_argument('--out', type=pathlib.Path, default=pathlib.Path('out/graph'))
    parser.add_argument('--scenario-file', help='a scenario YAML/JSON for the bridge')
    for name, kind in SCENARIO_FLAGS:
        parser.add_argument('--' + name.replace('_', '-'), dest=name, type=kind)
    args = parser.parse_args(argv)
    summary = run_episode(args, args.out, records(args),
                          scenario_from_args(args),
                          composed=args.composed, env=dict(os.environ))
    print(json.dumps({k: summary[k] for k in ('outcome', 'success', 'catastrophic',
                                               'sim_time_s', 'replan_hz', 'max_contact_force_n',
                                               'body_guard_s', 'body_yield_s', 'backoff_s',
                                               'tactile_frames',
                                               'tactile_frames_missed', 'lockstep_timeouts',
                                               'lockstep_resyncs', 'distance_to_target_m')}))
    return 0 if summary['success'] else 1


if __name__ == '__main__':
    sys.exit(main())
