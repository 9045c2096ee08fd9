"""Benchmark `bench-baselines --out DIR`: one planning call of each baseline on generated cabinets.

Scenes come from paip_sim_bridge's scenario generator (the E4 conditions: ``--objects`` objects,
``--fixed-probability``), seen through PERFECT perception (every object modelled with its true
footprint and theta, the cost map rasterised from them with paip_mapping's cost model), from the
home pose to each target. This isolates the planners from perception and measures what one
call costs and how often it yields a path at all; closed-loop success is the experiments' job.

Writes DIR/bench_baselines.jsonl (one line per query and method) and DIR/bench_baselines.json
(per method: plan success rate, failure reasons, solve time median and p99; for the model
method also the once-per-cost-map field set-up time), and prints it.
"""
from __future__ import annotations

import argparse
import json
import time
from collections import Counter
from pathlib import Path

import numpy as np
from tqdm import tqdm

from paip_bringup.baselines.apf import ApfConfig, ApfPlanner
from paip_bringup.baselines.rollout import MODELLED, PerceivedObject, RolloutConfig
from paip_bringup.baselines.simulation_planner import (
    SimPlannerConfig,
    SimulationPlanner,
    goal_occupant,
)
from paip_mapping.cost_model import (
    CostModelSettings,
    GridGeometry,
    PoolObject,
    footprint_mask,
    object_cell_cost,
)
from paip_sim_bridge.scenario import HOME_EE_XY, GeneratorConfig, Scenario, generate

GRID = 100
RES_M = 0.0055
ORIGIN = (0.30, 0.05)


def perceived(scenario: Scenario) -> list[PerceivedObject]:
    """Perfect perception of the scenario's objects."""
    return [PerceivedObject(o.id, o.footprint(), MODELLED, tuple(o.theta), o.operable())
            for o in scenario.objects]


def cost_map(objects: list[PerceivedObject]) -> np.ndarray:
    """OccupancyGrid values of the perfectly perceived objects (higher cost wins on overlap)."""
    geometry = GridGeometry(ORIGIN[0], ORIGIN[1], RES_M, GRID, GRID)
    settings = CostModelSettings()
    grid = np.zeros((GRID, GRID), dtype=np.int16)
    for o in objects:
        pool = PoolObject(o.id, np.asarray(o.footprint), np.asarray(o.theta), o.state, o.operable)
        mask = footprint_mask(pool, geometry)
        grid[mask] = np.maximum(grid[mask], object_cell_cost(pool, settings))
    return grid


def _summary(rows: list[dict]) -> dict:
    times = np.array([r['solve_time_s'] for r in rows]) * 1e3
    reasons = Counter(r['reason'].split(' at cell')[0].split(' (')[0].split(':')[0]
                      .replace('perceived object', 'an object').rstrip(' 0123456789')
                      for r in rows if not r['success'])
    free = [r['success'] for r in rows if not r['goal_occupied']]
    free_ms = np.array([r['solve_time_s'] for r in rows if not r['goal_occupied']]) * 1e3
    return {'queries': len(rows), 'plan_success': float(np.mean([r['success'] for r in rows])),
            'goal_free_queries': len(free),
            'plan_success_goal_free': float(np.mean(free)) if free else float('nan'),
            'solve_median_ms': float(np.median(times)),
            'solve_p99_ms': float(np.percentile(times, 99)),
            'goal_free_solve_median_ms': float(np.median(free_ms)) if free else float('nan'),
            'goal_free_solve_p99_ms': float(np.percentile(free_ms, 99)) if free else float('nan'),
            'failure_reasons': dict(reasons.most_common())}


def run(seed: int, scenarios: int, objects: int, fixed_probability: float, targets: int,
        candidates: int) -> list[dict]:
    """All queries; one row per (scenario, target, method)."""
    res = RES_M
    apf = ApfPlanner(ApfConfig(quadratic_radius=0.055 / res, influence_distance=0.033 / res,
                               goal_tolerance=0.008 / res, shortcut_clearance=1.0))
    sim = SimulationPlanner(SimPlannerConfig(candidate_count=candidates,
                                             rollout=RolloutConfig()), seed=seed)
    rows = []
    map_times_ms: list[float] = []
    origin = np.asarray(ORIGIN)
    try:
        for i in tqdm(range(scenarios), desc='scenarios'):
            scenario = generate(GeneratorConfig(seed=seed + i, object_count=objects,
                                                fixed_probability=fixed_probability,
                                                target_count=targets))
            pool = perceived(scenario)
            grid = cost_map(pool)
            t_map = time.perf_counter()
            apf.set_map(grid)
            map_times_ms.append((time.perf_counter() - t_map) * 1e3)
            start = np.asarray(HOME_EE_XY)
            for t, target in enumerate(scenario.targets):
                goal = np.asarray(target[:2])
                occupied = goal_occupant(goal, pool) is not None
                a = apf.plan((start - origin) / res, (goal - origin) / res)
                rows.append({'method': 'model', 'scenario_seed': seed + i, 'target': t,
                             'goal_occupied': occupied, 'success': a.success, 'reason': a.reason,
                             'solve_time_s': a.solve_time_s})
                sim.reset()
                s = sim.plan(start, goal, pool)
                rows.append({'method': 'simulation', 'scenario_seed': seed + i, 'target': t,
                             'goal_occupied': occupied, 'success': s.success, 'reason': s.reason,
                             'solve_time_s': s.solve_time_s, 'rollouts': len(s.outcomes),
                             'rollout_median_ms': float(np.median(
                                 [o.time_s for o in s.outcomes]) * 1e3) if s.outcomes else 0.0})
    finally:
        sim.close()
    for row in rows:
        if row['method'] == 'model':
            row['set_map_ms'] = map_times_ms[row['scenario_seed'] - seed]
    return rows


def main(argv: list[str] | None = None) -> int:
    """Command line: see the module docstring."""
    parser = argparse.ArgumentParser(prog='bench-baselines', description=__doc__.split('\n')[0])
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--scenarios', type=int, default=20)
    parser.add_argument('--objects', type=int, default=3)
    parser.add_argument('--fixed-probability', type=float, default=0.1)
    parser.add_argument('--targets', type=int, default=1)
    parser.add_argument('--candidates', type=int, default=8)
    parser.add_argument('--out', type=Path, required=True)
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    rows = run(args.seed, args.scenarios, args.objects, args.fixed_probability, args.targets,
               args.candidates)
    args.out.mkdir(parents=True, exist_ok=True)
    with open(args.out / 'bench_baselines.jsonl', 'w') as f:
        for row in rows:
            f.write(json.dumps(row) + '\n')
    summary = {'args': {k: (str(v) if isinstance(v, Path) else v) for k, v in vars(args).items()},
               'wall_time_s': time.perf_counter() - t0}
    for method in ('model', 'simulation'):
        summary[method] = _summary([r for r in rows if r['method'] == method])
    summary['model']['set_map_median_ms'] = float(np.median(
        [r['set_map_ms'] for r in rows if r['method'] == 'model']))
    sim_rows = [r for r in rows if r['method'] == 'simulation']
    summary['simulation']['rollout_median_ms'] = float(np.median(
        [r['rollout_median_ms'] for r in sim_rows if r['rollouts']]))
    text = json.dumps(summary, indent=1)
    (args.out / 'bench_baselines.json').write_text(text + '\n')
    print(text)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
