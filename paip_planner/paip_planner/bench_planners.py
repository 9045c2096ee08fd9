"""E1 (paper Fig. 4): 4 planners x 4 samplers on 100 cost maps x 4 queries, 0.02 s each.

Every combination runs through the same planning pipeline as the node (planning_core.GridPlanner:
free space first, operable cells when needed, the conservative validity table, shortening, the
exact cell-by-cell check); only the tier solver changes. See BUILT for how each combination is
made from what the OMPL 2.0.1 bindings offer. ``success`` is exact (reaches the goal, touches no
inoperable cell, re-checked here independently); ``within_limit`` also asks time_s <= the limit,
the paper's criterion. ``time_s`` is the whole ``plan()`` call as a caller sees it (sampler
set-up and learned inference included); loading a map (``map_setup_s``: validity tables and
component labels, once per map) is reported apart.
"""
from __future__ import annotations

import argparse
import gc
import itertools
import json
import pathlib
import time

import numpy as np

PLANNERS = ('rrtconnect', 'biest', 'bitstar', 'prm')
SAMPLER_NAMES = ('uniform', 'hybrid', 'static', 'learned')
BUILT = {
    ('rrtconnect', 'uniform'): 'OMPL RRTConnect (C++), its own uniform sampler (the node\'s)',
    ('rrtconnect', '*'): 'Python RRT-Connect drawing from the sampler (OMPL binds no '
                         'StateSpace sampler allocator)',
    ('biest', '*'): 'Python bidirectional EST (density-weighted node choice, expansion towards '
                    'the sampler point); OMPL BiEST is not bound',
    ('bitstar', 'uniform'): 'OMPL BITstar (C++), stop at the first solution',
    ('bitstar', '*'): 'Python lazy batch search (BIT*\'s core: A* with lazy edge checks over a '
                      'random geometric graph of sampler points, batches doubled)',
    ('prm', 'uniform'): 'OMPL PRM (C++), its own uniform valid-state sampler',
    ('prm', '*'): 'OMPL PRM (C++) with the sampler as a Python ValidStateSampler '
                  '(setValidStateSamplerAllocator)',
}


def built(planner: str, sampler: str) -> str:
    """How a combination was built."""
    return BUILT.get((planner, sampler), BUILT[(planner, '*')])


def make_planner(planner: str, sampler_name: str, seed: int, range_cells: float = 10.0,
                 **kwargs):
    """The GridPlanner of one combination."""
    from paip_planner.planning_core import GridPlanner, rrtconnect_solver
    from paip_planner.samplers import SAMPLERS
    from paip_planner.sampling_planners import (PY_PLANNERS, SampledOmplSolver,
                                                omplsolver_factory)
    if planner == 'rrtconnect' and sampler_name == 'uniform':
        factory = rrtconnect_solver(range_cells)
    elif planner in ('bitstar',) and sampler_name == 'uniform':
        factory = omplsolver_factory(planner, range_cells)
    elif planner == 'prm':
        if sampler_name == 'uniform':
            factory = omplsolver_factory('prm', range_cells)
        else:
            sampler = SAMPLERS[sampler_name](seed)
            inner = omplsolver_factory('prm', range_cells, sampler)

            def factory(space, inner=inner, sampler=sampler):
                return SampledOmplSolver(inner(space), sampler)
    else:
        sampler = SAMPLERS[sampler_name](seed)
        cls = PY_PLANNERS[planner]

        def factory(space, cls=cls, sampler=sampler):
            return cls(space, sampler, range_cells, seed)
    return GridPlanner(range_cells=range_cells, seed=seed, solver_factory=factory, **kwargs)


def load_maps(args) -> tuple[np.ndarray, np.ndarray]:
    """Maps from --maps F.npz, or generated from --seed."""
    if args.maps is not None:
        data = np.load(args.maps)
        maps, queries = data['cost_maps'].astype(np.float32), data['queries'].astype(np.int32)
        if maps.ndim != 3 or queries.ndim != 3 or queries.shape[-1] != 4 or len(maps) != len(
                queries):
            raise SystemExit('--maps: need cost_maps N x H x W and queries N x Q x 4')
        return maps, queries
    from paip_planner.maps import generate_map_set
    return generate_map_set(args.seed, args.count, args.size, args.queries_per_map)


def run_combination(planner_name: str, sampler_name: str, maps, queries, limit_s: float,
                    seed: int, out_file, progress, **kwargs) -> list[dict]:
    """Run every query of one combination; one JSON line per query, flushed as it goes."""
    from paip_planner import grid_geometry as gg
    planner = make_planner(planner_name, sampler_name, seed, **kwargs)
    gc.collect()
    gc.freeze()  # what earlier combinations left (rows, paths) no longer slows a GC pass
    rows = []
    for m, (grid, qs) in enumerate(zip(maps, queries)):
        t = time.perf_counter()
        planner.set_map(grid)
        setup_s = time.perf_counter() - t
        for q, (sc, sr, gcol, grow) in enumerate(qs.tolist()):
            start, goal = np.array([sc + 0.5, sr + 0.5]), np.array([gcol + 0.5, grow + 0.5])
            t, cpu = time.perf_counter(), time.process_time()
            result = planner.plan(start, goal, limit_s)
            time_s = time.perf_counter() - t
            cpu_s = time.process_time() - cpu
            exact = bool(result.success and gg.path_is_clear(grid, result.path)
                         and np.allclose(result.path[0], start)
                         and np.allclose(result.path[-1], goal))
            row = {'map': m, 'query': q, 'planner': planner_name, 'sampler': sampler_name,
                   'success': exact, 'time_s': time_s, 'cpu_s': cpu_s,
                   'within_limit': exact and time_s <= limit_s,
                   'path': np.round(result.path, 4).tolist() if result.success else [],
                   'length_cells': result.length_cells,
                   'operational_cost': result.operational_cost,
                   'tier': result.tier, 'reason': result.reason, 'map_setup_s': setup_s,
                   'crosses_inoperable': bool(result.success and not gg.path_is_clear(
                       grid, result.path))}
            out_file.write(json.dumps(row) + '\n')
            rows.append(row)
            progress.update(1)
        out_file.flush()
    return rows


def summarise(rows: list[dict]) -> dict:
    """Success and time statistics of one combination."""
    times = np.array([r['time_s'] for r in rows])
    ok = [r for r in rows if r['success']]
    return {'n': len(rows), 'success': 100.0 * len(ok) / len(rows),
            'within': 100.0 * sum(r['within_limit'] for r in rows) / len(rows),
            'median_ms': 1e3 * float(np.median(times)),
            'p99_ms': 1e3 * float(np.percentile(times, 99)),
            'max_ms': 1e3 * float(times.max()),
            'cpu_median_ms': 1e3 * float(np.median([r['cpu_s'] for r in rows])),
            'cpu_p99_ms': 1e3 * float(np.percentile([r['cpu_s'] for r in rows], 99)),
            'crossing': sum(r['crosses_inoperable'] for r in rows),
            'length': float(np.mean([r['length_cells'] for r in ok])) if ok else float('nan'),
            'op_cost': float(np.mean([r['operational_cost'] for r in ok])) if ok else float('nan'),
            'setup_ms': 1e3 * float(np.median([r['map_setup_s'] for r in rows]))}


def cost_ablation(maps, queries, limit_s, seed, progress) -> str:
    """What free-first + the cost-aware optimiser buy (RRT-Connect + uniform, same queries)."""
    import io
    variants = {'free first + cost-aware optimiser (default)': {},
                'free first, no optimiser (OMPL reduceVertices only)': {'cost_aware': False},
                'plain: cost < 1 valid, no free tier, no optimiser': {'free_first': False,
                                                                      'cost_aware': False}}
    results = {}
    for name, kwargs in variants.items():
        results[name] = run_combination('rrtconnect', 'uniform', maps, queries, limit_s, seed,
                                         io.StringIO(), progress, **kwargs)
    both = [i for i in range(len(next(iter(results.values()))))
            if all(r[i]['success'] for r in results.values())]
    lines = ['| variant | exact success % | mean operational cost (cells) | mean length (cells) '
             '| median ms | p99 ms |', '|---|---|---|---|---|---|']
    for name, rows in results.items():
        s = summarise(rows)
        cost = np.mean([rows[i]['operational_cost'] for i in both])
        length = np.mean([rows[i]['length_cells'] for i in both])
        lines.append(f'| {name} | {s["success"]:.1f} | {cost:.3f} | {length:.2f} | '
                     f'{s["median_ms"]:.2f} | {s["p99_ms"]:.2f} |')
    lines.append(f'\nCosts and lengths over the {len(both)} queries all variants solved. '
                 'Operational cost = integral of cell cost along the path (cells).')
    return '\n'.join(lines)


def plot(stats: dict, rows_by_combo: dict, path: pathlib.Path, limit_s: float) -> None:
    """Fig. 4 analogue: time distribution of successful queries and success rate per combo."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    names = [f'{p}\n{s}' for p, s in stats]
    fig, (ax_t, ax_s) = plt.subplots(2, 1, figsize=(12, 8), constrained_layout=True)
    data = [[1e3 * r['time_s'] for r in rows_by_combo[k] if r['success']] or [np.nan]
            for k in stats]
    ax_t.boxplot(data, showfliers=True)
    ax_t.set_xticks(range(1, len(names) + 1), names, fontsize=7)
    ax_t.set_yscale('log')
    ax_t.axhline(1e3 * limit_s, color='r', linestyle='--', label='limit')
    ax_t.set_ylabel('time of successful queries, ms')
    ax_t.legend()
    ax_s.bar(range(len(names)), [stats[k]['success'] for k in stats], label='exact')
    ax_s.bar(range(len(names)), [stats[k]['within'] for k in stats], alpha=0.6,
             label='exact and within the limit')
    ax_s.set_xticks(range(len(names)), names, fontsize=7)
    ax_s.set_ylabel('success, %')
    ax_s.set_ylim(0, 100)
    ax_s.legend()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    """``paip bench-planners``."""
    parser = argparse.ArgumentParser(prog='bench-planners', description=__doc__.split('\n')[0])
    parser.add_argument('--maps', type=pathlib.Path, help='npz with cost_maps and queries')
    parser.add_argument('--count', type=int, default=100, help='generated maps')
    parser.add_argument('--size', type=int, default=100, help='generated map side, cells')
    parser.add_argument('--queries-per-map', type=int, default=4)
    parser.add_argument('--planner', action='append', choices=PLANNERS,
                        help='select planner(s); default all')
    parser.add_argument('--sampler', action='append', choices=SAMPLER_NAMES,
                        help='select sampler(s); default all')
    parser.add_argument('--time-limit', type=float, default=0.02, help='s per query')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--cost-ablation', action='store_true',
                        help='also measure what free-first + cost-aware optimisation buy')
    parser.add_argument('--out', type=pathlib.Path, default=pathlib.Path('out/bench_planners'))
    args = parser.parse_args(argv)
    from tqdm import tqdm

    from paip_planner.planning_core import seed_ompl
    seed_ompl(args.seed)
    maps, queries = load_maps(args)
    combos = list(itertools.product(args.planner or PLANNERS, args.sampler or SAMPLER_NAMES))
    args.out.mkdir(parents=True, exist_ok=True)
    per_combo = queries.shape[0] * queries.shape[1]
    total = per_combo * (len(combos) + 3 * args.cost_ablation)
    stats, rows_by_combo = {}, {}
    with tqdm(total=total, desc='bench-planners') as progress, open(
            args.out / 'queries.jsonl', 'w') as out_file:
        for planner_name, sampler_name in combos:
            rows = run_combination(planner_name, sampler_name, maps, queries, args.time_limit,
                                   args.seed, out_file, progress)
            rows_by_combo[(planner_name, sampler_name)] = rows
            stats[(planner_name, sampler_name)] = summarise(rows)
        out_file.flush()
        ablation = (cost_ablation(maps, queries, args.time_limit, args.seed, progress)
                    if args.cost_ablation else '')
    write_summary(args, maps, queries, stats, ablation)
    plot(stats, rows_by_combo, args.out / 'planners.png', args.time_limit)
    print((args.out / 'summary.md').read_text())
    return 0


def write_summary(args, maps, queries, stats: dict, ablation: str) -> None:
    """DIR/summary.md."""
    source = str(args.maps) if args.maps else f'generated, seed {args.seed}'
    lines = ['# E1 planner benchmark\n',
             f'Command: `paip bench-planners {" ".join(_argv_echo(args))}`  ',
             f'Maps: {len(maps)} ({source}), {queries.shape[1]} queries each, '
             f'{100 * float((maps >= 1).mean()):.1f} % of cells inoperable, '
             f'{100 * float(((maps > 0) & (maps < 1)).mean()):.1f} % operable; time limit '
             f'{args.time_limit} s per query.\n',
             '| planner | sampler | exact success % | exact within limit % | median ms | p99 ms '
             '| max ms | CPU median / p99 ms | paths crossing inoperable | mean length '
             '| mean op. cost | built as |',
             '|---|---|---|---|---|---|---|---|---|---|---|---|']
    for (p, s), st in stats.items():
        lines.append(f'| {p} | {s} | {st["success"]:.1f} | {st["within"]:.1f} | '
                     f'{st["median_ms"]:.2f} | {st["p99_ms"]:.2f} | {st["max_ms"]:.2f} | '
                     f'{st["cpu_median_ms"]:.2f} / {st["cpu_p99_ms"]:.2f} | {st["crossing"]} | '
                     f'{st["length"]:.1f} | {st["op_cost"]:.3f} | '
                     f'{built(p, s)} |')
    setup = np.median([st['setup_ms'] for st in stats.values()])
    lines += ['', f'Times: wall time of the whole plan() call of each query (CPU: process time '
              'of the same call, all threads; it shows what contention on a shared machine '
              f'adds); map loading apart (median {setup:.2f} ms per map). Same pipeline for '
              'all: free space first, operable cells when needed, exact cell-by-cell check of '
              'every returned path. Lengths and operational costs (integral of cell cost along '
              'the path) in cells, over successful queries.']
    if ablation:
        lines += ['', '## What the cost handling buys (RRT-Connect + uniform)', '', ablation]
    (args.out / 'summary.md').write_text('\n'.join(lines) + '\n')


def _argv_echo(args) -> list[str]:
    out = []
    if args.maps:
        out += ['--maps', str(args.maps)]
    for p in args.planner or []:
        out += ['--planner', p]
    for s in args.sampler or []:
        out += ['--sampler', s]
    out += ['--time-limit', str(args.time_limit), '--seed', str(args.seed)]
    if args.cost_ablation:
        out.append('--cost-ablation')
    return out + ['--out', str(args.out)]


if __name__ == '__main__':
    raise SystemExit(main())
