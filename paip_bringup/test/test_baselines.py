"""The baseline planners of Fig. 7: potential field, B-spline candidates, PyBullet rollouts."""
import numpy as np
import pytest

from paip_bringup.baselines import apf, bspline
from paip_bringup.baselines.rollout import PerceivedObject, RolloutConfig, RolloutWorld
from paip_bringup.baselines.simulation_planner import SimPlannerConfig, SimulationPlanner
from paip_planner import grid_geometry as gg

MODELLED = 2


def square(cx, cy, half=0.03):
    return np.array([[cx - half, cy - half], [cx + half, cy - half],
                     [cx + half, cy + half], [cx - half, cy + half]])


def planner_on(grid):
    planner = apf.ApfPlanner()
    planner.set_map(grid)
    return planner


# ------------------------------------------------------------------ potential field (model-based)

def test_distance_transform_is_exact_euclidean():
    rng = np.random.default_rng(3)
    mask = rng.random((23, 31)) < 0.03
    rows, cols = np.nonzero(mask)
    r, c = np.mgrid[0:23, 0:31]
    brute = np.min((r[..., None] - rows) ** 2 + (c[..., None] - cols) ** 2, axis=-1)
    assert np.array_equal(apf.squared_distance_transform(mask), brute)


def test_apf_reaches_the_goal_in_an_open_map():
    result = planner_on(np.zeros((100, 100), np.int8)).plan((10.5, 10.5), (90.2, 80.3))
    assert result.success, result.reason
    assert np.allclose(result.path[0], (10.5, 10.5)) and np.allclose(result.path[-1], (90.2, 80.3))


def test_apf_goes_around_a_wall_without_touching_it():
    grid = np.zeros((100, 100), np.int8)
    grid[40:80, 50:53] = 100
    start, goal = (20.5, 60.5), (80.5, 30.5)
    result = planner_on(grid).plan(start, goal)
    assert result.success, result.reason
    assert np.allclose(result.path[-1], goal)
    assert gg.path_is_clear(grid / 100.0, result.path, limit=0.01)  # no object cell at all


def test_apf_treats_operable_cells_as_obstacles_too():
    grid = np.zeros((100, 100), np.int8)
    grid[40:80, 50:53] = 5                     # cheap to push for PaiP; an obstacle here
    result = planner_on(grid).plan((20.5, 60.5), (80.5, 30.5))
    assert result.success and gg.path_is_clear(grid / 100.0, result.path, limit=0.01)


@pytest.mark.parametrize('cost', [5, 100])
def test_apf_fails_clearly_when_the_goal_is_inside_an_object(cost):
    grid = np.zeros((100, 100), np.int8)
    grid[45:55, 70:80] = cost
    result = planner_on(grid).plan((20.5, 50.5), (75.0, 50.0))
    assert not result.success
    assert 'goal inside an object' in result.reason and f'cost {cost}' in result.reason


def test_apf_reports_a_local_minimum_in_a_u_trap():
    grid = np.zeros((100, 100), np.int8)
    grid[30:70, 60:63] = 100                   # the bottom of the U faces the start
    grid[30:33, 40:63] = 100
    grid[67:70, 40:63] = 100
    result = planner_on(grid).plan((20.5, 50.5), (80.5, 50.5))
    assert not result.success
    assert result.reason.startswith('local minimum')
    stuck = np.asarray(result.stuck_at)
    assert 40 <= stuck[0] < 60 and 33 <= stuck[1] < 67     # inside the U, short of the goal
    assert np.allclose(result.path[0], (20.5, 50.5))       # the partial path leads there


def test_apf_unknown_cells_follow_the_configuration():
    grid = np.zeros((60, 60), np.int8)
    grid[:, 28:32] = -1                        # an unseen band across the whole map
    assert planner_on(grid).plan((10.5, 30.5), (50.5, 30.5)).success
    blocked = apf.ApfPlanner(apf.ApfConfig(unknown_is_obstacle=True))
    blocked.set_map(grid)
    result = blocked.plan((10.5, 30.5), (50.5, 30.5))
    assert not result.success and result.reason.startswith('local minimum')


def test_apf_escapes_when_the_start_is_inside_an_object():
    grid = np.zeros((60, 60), np.int8)
    grid[25:35, 10:20] = 40
    result = planner_on(grid).plan((15.5, 30.5), (50.5, 30.5))
    assert result.success, result.reason


def test_apf_refuses_malformed_maps_and_points():
    planner = apf.ApfPlanner()
    with pytest.raises(ValueError):
        planner.set_map(np.zeros(10))
    with pytest.raises(ValueError):
        planner.set_map(np.full((5, 5), 120))
    planner.set_map(np.zeros((10, 10)))
    assert 'outside the map' in planner.plan((np.nan, 1.0), (5.0, 5.0)).reason
    assert 'outside the map' in planner.plan((1.0, 1.0), (15.0, 5.0)).reason


# ------------------------------------------------------------------ B-spline candidates

def test_bspline_candidates_start_at_the_start_and_end_at_the_goal():
    rng = np.random.default_rng(7)
    start, goal = np.array([0.40, 0.10]), np.array([0.70, 0.50])
    lo, hi = np.array([0.30, 0.05]), np.array([0.85, 0.60])
    candidates = bspline.random_candidates(rng, start, goal, 6, 3, 0.1, lo, hi)
    assert len(candidates) == 6
    for control in candidates:
        path = bspline.sample_polyline(control, 0.01)
        assert np.allclose(path[0], start) and np.allclose(path[-1], goal)
        assert np.all(path >= lo - 1e-9) and np.all(path <= hi + 1e-9)   # convex hull property
        steps = np.linalg.norm(np.diff(path, axis=0), axis=1)
        assert steps.max() < 0.03
    straight = bspline.sample_polyline(candidates[0], 0.01)
    normal = np.array([-(goal - start)[1], (goal - start)[0]])
    assert np.allclose((straight - start) @ normal, 0.0, atol=1e-12)
    assert len({tuple(np.round(c[1], 6)) for c in candidates[1:]}) == 5    # they differ


def test_bspline_basis_is_a_partition_of_unity():
    knots = bspline.clamped_knots(7)
    basis = bspline.basis_matrix(np.linspace(0.0, 1.0, 41), knots)
    assert basis.shape == (41, 7)
    assert np.allclose(basis.sum(axis=1), 1.0) and basis.min() >= -1e-12


# ------------------------------------------------------------------ rollouts (real PyBullet)

@pytest.fixture(scope='module')
def world():
    w = RolloutWorld(RolloutConfig())
    yield w
    w.close()


STRAIGHT = np.array([[0.575, 0.10], [0.575, 0.45]])


def test_rollout_pushes_a_light_box_out_of_the_way(world):
    world.load([PerceivedObject(1, square(0.575, 0.25))], STRAIGHT[0])
    outcome = world.rollout(STRAIGHT)
    assert outcome.valid, outcome.reason
    assert outcome.pushed_m[1] > 0.05                     # it really moved
    assert outcome.final_error_m < 0.01
    assert 0.5 < outcome.max_force_n < RolloutConfig().force_limit_n


def test_rollout_reports_a_fixed_object_as_blocking(world):
    fixed = PerceivedObject(2, square(0.575, 0.25), state=MODELLED,
                            theta=(400.0, 400.0, 20.0), operable=False)
    world.load([fixed], STRAIGHT[0])
    outcome = world.rollout(STRAIGHT)
    assert not outcome.valid
    assert outcome.blocked_by == 2 and 2 in outcome.touched_inoperable
    assert outcome.final_error_m > 0.1


def test_rollout_with_a_stiff_modelled_object_is_stopped(world):
    stiff = PerceivedObject(3, square(0.575, 0.25), state=MODELLED, theta=(350.0, 250.0, 15.0))
    world.load([stiff], STRAIGHT[0])
    outcome = world.rollout(STRAIGHT)
    assert not outcome.valid and outcome.blocked_by == 3


def test_simulation_planner_goes_around_a_fixed_object_and_refuses_an_occupied_goal():
    planner = SimulationPlanner(SimPlannerConfig(candidate_count=12, lateral_spread_m=0.12),
                                seed=1)
    try:
        fixed = PerceivedObject(2, square(0.575, 0.25, 0.05), state=MODELLED,
                                theta=(400.0, 400.0, 20.0), operable=False)
        light = PerceivedObject(1, square(0.42, 0.35))
        result = planner.plan([0.575, 0.08], [0.575, 0.45], [fixed, light])
        assert result.success, result.reason
        assert not result.outcomes[0].valid                  # the straight line hits it
        assert result.outcome.valid and not result.outcome.touched_inoperable
        assert np.allclose(result.path[0], [0.575, 0.08]) and np.allclose(result.path[-1],
                                                                           [0.575, 0.45])
        occupied = planner.plan([0.575, 0.08], [0.42, 0.35], [fixed, light])
        assert not occupied.success and 'goal inside perceived object 1' in occupied.reason
    finally:
        planner.close()


def test_a_per_call_time_budget_stops_the_candidates_after_the_first_rollout():
    """The node passes its sim-time budget at the measured sim-to-wall rate per call; a budget
    already spent still rolls one candidate out (a plan needs one), and no more."""
    planner = SimulationPlanner(SimPlannerConfig(candidate_count=6), seed=1)
    try:
        light = PerceivedObject(1, square(0.42, 0.35))
        assert len(planner.plan([0.575, 0.08], [0.575, 0.45], [light], 0.0).outcomes) == 1
        planner.reset()
        assert len(planner.plan([0.575, 0.08], [0.575, 0.45], [light], 60.0).outcomes) == 6
    finally:
        planner.close()


def test_bench_baselines_command_writes_its_files(tmp_path):
    from paip_bringup.baselines import bench_baselines
    assert bench_baselines.main(['--scenarios', '2', '--candidates', '2', '--out',
                                 str(tmp_path)]) == 0
    lines = (tmp_path / 'bench_baselines.jsonl').read_text().splitlines()
    assert len(lines) == 4
    summary = (tmp_path / 'bench_baselines.json').read_text()
    assert '"model"' in summary and '"simulation"' in summary


def test_reanchored_last_path_drops_the_via_points_already_passed():
    from paip_bringup.baselines.simulation_planner import reanchor
    control = np.array([[0.0, 0.0], [0.1, 0.2], [0.3, 0.3], [0.4, 0.5]])
    again = reanchor(control, np.array([0.2, 0.3]), np.array([0.4, 0.5]))
    assert np.allclose(again, [[0.2, 0.3], [0.3, 0.3], [0.4, 0.5]])


def test_apf_starts_from_the_nearest_cell_when_the_arm_is_just_outside_the_map():
    result = planner_on(np.zeros((50, 50), np.int8)).plan((25.0, -2.0), (25.5, 40.5))
    assert result.success and np.allclose(result.path[0], (25.0, -2.0))
