"""Samplers, the Python planners and the benchmark command, on small maps with known answers."""
import json

import numpy as np
import pytest

from paip_planner import grid_geometry as gg
from paip_planner.bench_planners import main as bench_main
from paip_planner.bench_planners import make_planner
from paip_planner.ros_convert import occupancy_to_cost
from paip_planner.samplers import SAMPLERS

LIMIT_S = 5.0  # correctness, not speed: generous, so a loaded machine does not fail it


def wall_with_gap() -> np.ndarray:
    grid = np.zeros((40, 40))
    grid[:, 20] = 1.0
    grid[30:33, 20] = 0.0
    return grid


@pytest.mark.parametrize('planner, sampler', [
    ('rrtconnect', 'hybrid'), ('biest', 'uniform'), ('biest', 'static'),
    ('bitstar', 'uniform'), ('bitstar', 'hybrid'), ('prm', 'static'), ('rrtconnect', 'learned')])
def test_every_kind_of_combination_solves_a_wall_with_a_gap(planner, sampler):
    grid = wall_with_gap()
    p = make_planner(planner, sampler, seed=3)
    p.set_map(grid)
    result = p.plan((5.5, 5.5), (35.5, 5.5), LIMIT_S)
    assert result.success, result.reason
    assert gg.path_is_clear(grid, result.path)
    assert result.path[:, 1].max() >= 30.0   # it went through the gap


@pytest.mark.parametrize('name', sorted(SAMPLERS))
def test_samplers_stay_inside_the_map(name):
    grid = wall_with_gap()[:, :30]
    sampler = SAMPLERS[name](seed=0)
    sampler.prepare(grid, np.array([5.5, 5.5]), np.array([25.5, 35.5]))
    pts = np.array([sampler.sample() for _ in range(600)])
    assert np.all(pts >= 0.0) and np.all(pts[:, 0] < 30) and np.all(pts[:, 1] < 40)


def test_hybrid_sampler_favours_obstacle_borders():
    grid = wall_with_gap()
    sampler = SAMPLERS['hybrid'](seed=0)
    sampler.prepare(grid, np.array([5.5, 5.5]), np.array([35.5, 5.5]))
    pts = np.array([sampler.sample() for _ in range(2000)])
    near_wall = np.mean(np.abs(pts[:, 0] - 20.5) < 1.5)
    assert near_wall > 0.3   # uniform would put about 7.5 % there


def test_learned_heat_map_follows_the_query():
    from paip_planner.learned_sampler import load_model, predict
    grid = np.zeros((100, 100), dtype=np.float32)
    heat = predict(load_model(), grid, np.array([10.5, 10.5]), np.array([90.5, 90.5]))
    assert heat.shape == (100, 100)
    diagonal = np.mean([heat[i, i] for i in range(15, 85)])
    off = np.mean([heat[i, 99 - i] for i in range(15, 85) if abs(i - (99 - i)) > 20])
    assert diagonal > 2.0 * off


def test_occupancy_values_map_to_costs():
    data = [0, 1, 99, 100, -1, 50]
    grid = occupancy_to_cost(data, 3, 2, unknown_cost=0.25)
    assert grid.shape == (2, 3)
    assert grid.ravel()[[0, 1, 3, 4]].tolist() == [0.0, 0.0, 1.0, 0.25]
    assert 0.99 <= grid.ravel()[2] < 1.0
    assert grid.ravel()[5] == pytest.approx(0.5)
    with pytest.raises(ValueError, match='cells'):
        occupancy_to_cost(data, 4, 2, 0.0)


def test_bench_planners_writes_one_line_per_query_from_a_maps_file(tmp_path):
    maps = np.stack([wall_with_gap(), np.zeros((40, 40))]).astype(np.float32)
    queries = np.array([[[5, 5, 35, 5], [5, 35, 35, 35]], [[2, 2, 37, 37], [2, 37, 37, 2]]],
                       dtype=np.int32)
    np.savez(tmp_path / 'm.npz', cost_maps=maps, queries=queries)
    out = tmp_path / 'out'
    # 5 s per query, not 1: one query failed at 1 s in a CI run beside a two-worker experiment
    assert bench_main(['--maps', str(tmp_path / 'm.npz'), '--planner', 'rrtconnect',
                       '--sampler', 'uniform', '--sampler', 'static', '--time-limit', '5.0',
                       '--out', str(out)]) == 0
    rows = [json.loads(line) for line in (out / 'queries.jsonl').read_text().splitlines()]
    assert len(rows) == 2 * 2 * 2
    for row in rows:
        assert {'map', 'query', 'planner', 'sampler', 'success', 'time_s', 'path',
                'length_cells', 'operational_cost'} <= set(row)
        assert row['success'], row['reason']
        q = queries[row['map'], row['query']]
        assert row['path'][0] == [q[0] + 0.5, q[1] + 0.5]
        assert gg.path_is_clear(maps[row['map']], np.array(row['path']))
    assert 'rrtconnect' in (out / 'summary.md').read_text()
    assert (out / 'planners.png').stat().st_size > 0
