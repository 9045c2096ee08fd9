"""``paip experiment``: the paper's closed-loop experiments E3, E4 and E5 (section V).

Each episode is one run of the whole graph, as separate processes, in its own ROS_DOMAIN_ID
(reserved through domain_coordinator), so that ``--workers`` episodes run side by side without
cross-talk. Scenario seeds are ``--seed`` + episode index, so a condition's episodes are the
same scenarios for every planner. Results: DIR/episodes.jsonl (one line per episode), and per
condition a markdown table (DIR/summary.md) and a bar plot (DIR/success.png).

DIR/experiment.json holds the settings every episode of DIR shares (experiment, planner,
budget, stepping, target placement, the graph parameters' content), so that ``--resume`` can
go on with a stopped run without mixing episodes run another way: it keeps every line of the
folder that ended with a result (not an error), runs only the episodes still missing, and
the table and plot cover the whole folder.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import pathlib
import sys
import threading
from collections import defaultdict
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass

from domain_coordinator import domain_id as reserve_domain_id
from tqdm import tqdm

from paip_bringup.cli import EXIT_INTERRUPTED
from paip_bringup.demo import fig8_scenario_file
from paip_bringup.graph import default_params_file
from paip_bringup.run_graph import (add_episode_arguments, add_record_arguments, records,
                                    run_episode)
from paip_bringup.testing import graph_environment
from paip_sim_bridge.scenario import DEFAULT_TARGET_PLACEMENT, TARGET_PLACEMENTS


@dataclass(frozen=True)
class Condition:
    """One column of a figure: a name and the bridge's scenario parameters."""

    name: str
    scenario: dict


def conditions(experiment: str,
               target_placement: str = DEFAULT_TARGET_PLACEMENT) -> list[Condition]:
    """The conditions of E3 (Fig. 5), E4 (Fig. 7) and E5 (Fig. 8).

    In E3 and E4 every movable object is operable (inoperable_probability 0): the paper's
    variables are the object count and the fixed probability, and its stress test is "movable
    objects at zero fixed probability", so fixation is the only way an object is inoperable.
    The paper does not say how often its targets lie inside an object: ``target_placement``
    'mixed' (the default) puts about half of them there, 'occupied' every one it can, the case
    Fig. 6 shows as representative, 'covered' every one, moving an object over the target
    where none reaches it (see paip_sim_bridge.scenario.TARGET_PLACEMENTS).
    """
    def generated(objects: int, fixed: float, targets: int = 1) -> dict:
        return {'object_count': objects, 'fixed_probability': fixed,
                'inoperable_probability': 0.0, 'target_count': targets,
                'target_placement': target_placement}
    if experiment == 'e3':
        return [Condition(f'objects_{n}', generated(n, 0.0)) for n in range(6, 16)]
    if experiment == 'e4':
        return ([Condition(f'objects_{n}', generated(n, 0.1)) for n in range(1, 7)]
                + [Condition(f'fixed_{p:.1f}', generated(3, p)) for p in (0.0, 0.1, 0.2, 0.3)]
                + [Condition('targets_3', generated(3, 0.1, targets=3))])
    if experiment == 'e5':
        return [Condition('fig8_cabinet', {'scenario_file': str(fig8_scenario_file())})]
    raise ValueError(f"unknown experiment '{experiment}' (e3, e4 or e5)")


def episode_line(experiment: str, condition: Condition, planner: str, seed: int,
                 summary: dict) -> dict:
    """The JSON line of one episode."""
    return {'experiment': experiment, 'condition': condition.name, 'planner': planner,
            'seed': seed,
            # absent from older lines; None for a scenario file (E5)
            'target_placement': condition.scenario.get('target_placement'),
            'success': summary['success'],
            'catastrophic': summary['catastrophic'], 'outcome': summary['outcome'],
            'sim_time_s': summary['sim_time_s'], 'wall_time_s': summary['wall_time_s'],
            'replan_hz': summary['replan_hz'],
            # where the controller's safety behaviours acted (absent from older summaries)
            'max_contact_force_n': summary.get('max_contact_force_n', 0.0),
            'body_guard_s': summary.get('body_guard_s', 0.0),
            'body_yield_s': summary.get('body_yield_s', 0.0),
            'backoff_s': summary.get('backoff_s', 0.0),
            # skin frames perception never got (absent from older summaries)
            'tactile_frames_missed': summary.get('tactile_frames_missed', 0),
            'tactile_frames': summary.get('tactile_frames', 0),
            # steps the bridge took without the answer in lockstep (absent from older lines)
            'lockstep_timeouts': summary.get('lockstep_timeouts', 0),
            'lockstep_resyncs': summary.get('lockstep_resyncs', 0),
            # how far from the next target it ended, m (absent from older lines)
            'distance_to_target_m': summary.get('distance_to_target_m', -1.0)}


def run_settings(args: argparse.Namespace) -> dict:
    """What every episode of one output folder must share (seeds and workers may differ)."""
    params = args.params_file or default_params_file()
    return {'experiment': args.experiment, 'planner': args.planner, 'budget_s': args.budget,
            'mode': args.mode, 'real_time_factor': args.real_time_factor,
            'target_placement': args.target_placement,
            'params_sha256': hashlib.sha256(pathlib.Path(params).read_bytes()).hexdigest()}


def episode_key(line: dict) -> tuple[str, int]:
    """An episode's place in a run: its condition and scenario seed."""
    return line['condition'], int(line['seed'])


def resumable_lines(out: pathlib.Path, settings: dict) -> list[dict]:
    """The finished lines of out/episodes.jsonl; ValueError where out was run another way."""
    recorded_file, jsonl = out / 'experiment.json', out / 'episodes.jsonl'
    if not recorded_file.exists():
        if not jsonl.exists():
            return []       # nothing run there yet: a resume is a start
        raise ValueError(f'{recorded_file} is missing: cannot tell how its episodes were run')
    recorded = json.loads(recorded_file.read_text())
    changed = sorted(k for k in settings if recorded.get(k) != settings[k])
    if changed:
        diff = ', '.join(f'{k}: {recorded.get(k)!r} there, {settings[k]!r} now' for k in changed)
        raise ValueError(f'{out} was run with other settings ({diff})')
    lines = []
    for number, text in enumerate(jsonl.read_text().splitlines() if jsonl.exists() else [], 1):
        try:
            lines.append(json.loads(text))
        except ValueError:   # a line cut short by a killed run: that episode runs again
            print(f'paip experiment: {jsonl}:{number} is not a JSON line; its episode runs '
                  'again', file=sys.stderr)
    return [line for line in lines if not str(line['outcome']).startswith('error:')]


def out_of_step(line: dict) -> bool:
    """The episode's bridge stepped without an answer after its controller was up."""
    return line.get('lockstep_timeouts', 0) > 0 or line.get('lockstep_resyncs', 0) > 0


def summary_table(lines: list[dict]) -> str:
    """Markdown: success rate, catastrophes, times and replan rate per condition.

    'out of step' counts the episodes whose bridge stepped at least once without the
    controller's answer in lockstep (a late answer, DIR/episodes.jsonl's lockstep_timeouts):
    the number that says whether a condition's results ran as designed.
    """
    groups: dict[tuple[str, str], list[dict]] = defaultdict(list)
    for line in lines:
        groups[(line['condition'], line['planner'])].append(line)
    rows = ['| condition | planner | episodes | success | catastrophic | sim time (s, mean) '
            '| replan (Hz, mean) | out of step |', '|---|---|---|---|---|---|---|---|']
    for (condition, planner), group in groups.items():
        n = len(group)
        rows.append(
            f'| {condition} | {planner} | {n} | {sum(g["success"] for g in group) / n:.1%} | '
            f'{sum(g["catastrophic"] for g in group)} | '
            f'{sum(g["sim_time_s"] for g in group) / n:.1f} | '
            f'{sum(g["replan_hz"] for g in group) / n:.1f} | '
            f'{sum(out_of_step(g) for g in group)} |')
    return '\n'.join(rows) + '\n'


def save_plot(lines: list[dict], path: pathlib.Path) -> None:
    """Success rate per condition, one bar per condition."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    groups: dict[str, list[bool]] = defaultdict(list)
    for line in lines:
        groups[line['condition']].append(line['success'])
    names = list(groups)
    fig, ax = plt.subplots(figsize=(max(4, len(names) * 0.7), 3.5))
    ax.bar(names, [100 * sum(v) / len(v) for v in groups.values()], color='tab:green')
    ax.set_ylabel('success (%)')
    ax.set_ylim(0, 100)
    ax.tick_params(axis='x', rotation=45)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    """Run an experiment and write its episodes, table and plot."""
    parser = argparse.ArgumentParser(prog='paip experiment', description=__doc__.splitlines()[0])
    parser.add_argument('experiment', choices=('e3', 'e4', 'e5'))
    add_episode_arguments(parser)
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--episodes', type=int, default=10, help='episodes per condition')
    parser.add_argument('--workers', type=int, default=2)
    parser.add_argument('--condition', action='append', help='run only these conditions')
    parser.add_argument('--target-placement', choices=TARGET_PLACEMENTS,
                        default=DEFAULT_TARGET_PLACEMENT,
                        help="E3 and E4: 'occupied' puts every target inside an operable "
                        "object where one reaches the target window (the case of Fig. 6); "
                        "'covered' also moves one there where none does")
    # Recording reads failures a run cannot reproduce alone (a cabinet lost in a run is often
    # solved when run again by itself); it is not a setting --resume compares, but the bag
    # costs the supervisor CPU (docs/architecture.md), about 35 MB per minute of sim time.
    add_record_arguments(parser)
    parser.add_argument('--out', type=pathlib.Path, default=pathlib.Path('out/experiment'))
    parser.add_argument('--resume', action='store_true',
                        help='keep the finished episodes already in --out (run with the same '
                        'settings) and run only the others')
    args = parser.parse_args(argv)
    selected = [c for c in conditions(args.experiment, args.target_placement)
                if not args.condition or c.name in args.condition]
    jobs = [(c, args.seed + i) for c in selected for i in range(args.episodes)]
    settings = run_settings(args)
    kept: list[dict] = []
    if args.resume:
        try:
            kept = resumable_lines(args.out, settings)
        except ValueError as error:
            parser.error(f'--resume: {error}')
        done = {episode_key(line) for line in kept}
        jobs = [(c, s) for c, s in jobs if (c.name, s) not in done]
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / 'experiment.json').write_text(json.dumps(settings, indent=1) + '\n')
    lines: list[dict] = list(kept)
    lock = threading.Lock()
    stop = threading.Event()

    def run(condition: Condition, seed: int) -> dict:
        with reserve_domain_id() as domain:
            out = args.out / 'episodes' / f'{condition.name}-seed{seed}'
            env = dict(os.environ, **graph_environment(domain, out / 'ros_log'))
            try:
                summary = run_episode(args, out, record=records(args),
                                      scenario={**condition.scenario, 'seed': seed}, env=env,
                                      stop=stop)
            except (RuntimeError, TimeoutError) as error:
                # A crashed or hung episode counts as a failure and says why; the run goes on.
                summary = {'success': False, 'catastrophic': False, 'outcome': f'error: {error}',
                           'sim_time_s': 0.0, 'wall_time_s': 0.0, 'replan_hz': 0.0}
        return episode_line(args.experiment, condition, args.planner, seed, summary)

    pool = ThreadPoolExecutor(max_workers=args.workers)
    try:
        with open(args.out / 'episodes.jsonl', 'w') as jsonl:
            jsonl.writelines(json.dumps(line) + '\n' for line in kept)
            jsonl.flush()
            futures = [pool.submit(run, c, s) for c, s in jobs]
            for future in tqdm(as_completed(futures), total=len(futures), desc=args.experiment):
                line = future.result()
                with lock:
                    lines.append(line)
                    jsonl.write(json.dumps(line) + '\n')
                    jsonl.flush()
    except KeyboardInterrupt:   # Ctrl-C, or SIGTERM (paip's verbs take it as Ctrl-C)
        stop.set()              # the running episodes stop their nodes; no new one starts
        pool.shutdown(wait=True, cancel_futures=True)
        print(f'paip experiment: stopped; {len(lines)} of {len(jobs) + len(kept)} episodes in '
              f'{args.out / "episodes.jsonl"} (the same command with --resume goes on)',
              file=sys.stderr)
        return EXIT_INTERRUPTED
    pool.shutdown()
    names = [c.name for c in conditions(args.experiment, args.target_placement)]
    lines.sort(key=lambda line: (names.index(line['condition']), int(line['seed'])))
    (args.out / 'summary.md').write_text(summary_table(lines))
    save_plot(lines, args.out / 'success.png')
    print(summary_table(lines))
    return 0


if __name__ == '__main__':
    sys.exit(main())
