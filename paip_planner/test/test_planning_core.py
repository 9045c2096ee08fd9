"""Planning core on maps with a known answer, and the exact-path property."""
import time

import numpy as np
import pytest
from hypothesis import example, given, settings, strategies as st

from paip_planner import grid_geometry as gg
from paip_planner.maps import generate_map_set
from paip_planner import planning_core
from paip_planner.planning_core import GridPlanner, conservative_validity, seed_ompl

LIMIT_S = 0.5  # generous: these tests check answers, not speed (benchmarks do that)


def corridor_map() -> np.ndarray:
    """Blocked everywhere except a one-cell-wide L-shaped corridor."""
    grid = np.ones((40, 40))
    grid[5, 5:35] = 0.0
    grid[5:35, 34] = 0.0
    return grid


def wall_map(gap_cost: float) -> np.ndarray:
    """A vertical inoperable wall at column 20 with one 3-cell gap of the given cost."""
    grid = np.zeros((40, 40))
    grid[:, 20] = 1.0
    grid[18:21, 20] = gap_cost
    return grid


def planner_for(grid: np.ndarray, **kwargs) -> GridPlanner:
    planner = GridPlanner(seed=1, **kwargs)
    planner.set_map(grid)
    return planner


def test_one_cell_corridor_is_followed_exactly():
    grid = corridor_map()
    result = planner_for(grid).plan((5.5, 5.5), (34.5, 34.5), LIMIT_S)
    assert result.success, result.reason
    assert gg.path_is_clear(grid, result.path)
    assert result.path[0] == pytest.approx([5.5, 5.5])
    assert result.path[-1] == pytest.approx([34.5, 34.5])
    # 29 + 29 cells between the centres; cutting the corner inside the corridor saves < 1 cell
    assert 57.0 <= result.length_cells <= 62.0
    assert result.operational_cost == pytest.approx(0.0)


def test_wall_with_operable_gap_goes_through_the_gap_at_its_cost():
    grid = wall_map(gap_cost=0.5)
    result = planner_for(grid).plan((5.5, 5.5), (35.5, 35.5), LIMIT_S)
    assert result.success, result.reason
    assert result.tier == 'operable'
    cells = np.vstack([gg.segment_cells(a, b)[0]
                       for a, b in zip(result.path[:-1], result.path[1:])])
    crossing = cells[cells[:, 0] == 20]
    assert len(crossing) > 0 and np.all((crossing[:, 1] >= 18) & (crossing[:, 1] <= 20))
    # crossing one column of cost 0.5 costs at least 0.5 cell-cost
    assert result.operational_cost >= 0.5 - 1e-6
    assert gg.path_is_clear(grid, result.path)


def test_free_gap_is_preferred_over_a_shorter_operable_one():
    grid = wall_map(gap_cost=0.9)
    grid[2:4, 20] = 0.0            # a free gap far from the straight line
    result = planner_for(grid).plan((5.5, 20.5), (35.5, 20.5), LIMIT_S)
    assert result.success, result.reason
    assert result.tier == 'free'
    assert result.operational_cost == pytest.approx(0.0)


def test_a_push_leg_goes_straight_through_operable_cells_and_never_through_inoperable():
    grid = np.zeros((40, 40))
    grid[15:25, 15:25] = 0.3                       # an operable object across the line
    planner = planner_for(grid)
    straight = planner.plan_straight((5.5, 20.5), (30.5, 20.5))
    assert straight.success and straight.tier == 'operable'
    np.testing.assert_allclose(straight.path, [[5.5, 20.5], [30.5, 20.5]])
    assert straight.operational_cost == pytest.approx(0.3 * 10.0, rel=0.05)
    # the search would go round it through free cells: a different path
    assert planner.plan((5.5, 20.5), (30.5, 20.5), LIMIT_S).tier == 'free'
    grid[20, 10] = 1.0                              # one inoperable cell on the line
    planner.set_map(grid)
    blocked = planner.plan_straight((5.5, 20.5), (30.5, 20.5))
    assert not blocked.success and 'blocked cell' in blocked.reason
    assert 'goal in an inoperable' in planner.plan_straight((5.5, 20.5), (10.5, 20.5)).reason
    # through a point back on the line, round the inoperable cell
    via = planner.plan_straight((5.5, 15.5), (30.5, 20.5), via=(12.5, 20.5))
    assert via.success
    np.testing.assert_allclose(via.path, [[5.5, 15.5], [12.5, 20.5], [30.5, 20.5]])


def test_fully_blocked_wall_is_reported_not_connected():
    grid = wall_map(gap_cost=1.0)
    result = planner_for(grid).plan((5.5, 5.5), (35.5, 35.5), LIMIT_S)
    assert not result.success
    assert 'not connected' in result.reason


@pytest.mark.parametrize('start, goal, reason', [
    ((-1.0, 5.0), (30.5, 30.5), 'start outside the map'),
    ((5.5, 5.5), (40.0, 10.0), 'goal outside the map'),
    ((float('nan'), 5.0), (30.5, 30.5), 'start outside the map'),
    ((5.5, 5.5), (10.5, 10.5), 'goal in an inoperable cell'),
    ((10.5, 10.5), (30.5, 30.5), 'start in an inoperable cell'),
])
def test_bad_endpoints_get_a_clear_reason(start, goal, reason):
    grid = np.zeros((40, 40))
    grid[8:13, 8:13] = 1.0          # an inoperable object around (10, 10)
    result = planner_for(grid).plan(start, goal, LIMIT_S)
    assert not result.success
    assert result.reason == reason


@pytest.mark.parametrize('grid, message', [
    (np.full((40, 40), np.nan), 'NaN'),
    (np.zeros(40), '2-D'),
    (np.full((40, 40), 1.5), r'\[0, 1\]'),
    (np.zeros((30, 40)), 'expected'),
])
def test_bad_grids_are_refused(grid, message):
    planner = GridPlanner(expected_shape=(40, 40))
    with pytest.raises(ValueError, match=message):
        planner.set_map(grid)


def test_map_change_is_used():
    grid = np.zeros((40, 40))
    planner = planner_for(grid)
    straight = planner.plan((2.5, 20.5), (37.5, 20.5), LIMIT_S)
    assert straight.success and len(straight.path) == 2
    grid[10:30, 15:25] = 1.0
    planner.set_map(grid)
    detour = planner.plan((2.5, 20.5), (37.5, 20.5), LIMIT_S)
    assert detour.success and len(detour.path) > 2
    assert gg.path_is_clear(grid, detour.path)


def test_seeded_planners_repeat_their_paths():
    """Two planners seeded alike give the same paths for the same queries (OMPL's sampling
    included: unseeded, OMPL draws each planner's seed from the clock)."""
    grid = np.zeros((100, 100))
    grid[20:80, 45:55] = 1.0
    grid[50:52, 45:55] = 0.0                      # a two-cell gap in a wall

    def paths():
        seed_ompl(7)
        planner = GridPlanner(seed=7)
        planner.set_map(grid)
        return [planner.plan((10.0, 50.0), (90.0, 50.0), 1.0).path for _ in range(3)]
    first, second = paths(), paths()
    assert all(len(path) > 0 for path in first)
    for a, b in zip(first, second):
        np.testing.assert_array_equal(a, b)


def slowed_checker(self, slow_down_s: float = 20e-6):
    """GridSpace._make_checker of a slower machine: the same answers, each 20 us later."""
    fast = ORIGINAL_CHECKER(self)

    def is_valid(state, fast=fast, clock=time.perf_counter) -> bool:
        end = clock() + slow_down_s
        while clock() < end:
            pass
        return fast(state)
    return is_valid


ORIGINAL_CHECKER = planning_core.GridSpace._make_checker


def test_an_iteration_budget_gives_the_same_plans_on_a_slower_machine(monkeypatch):
    """With search_iterations the plan depends on map, query and seed, not on the CPU's speed:
    the load changed plans while the budget was wall time alone (README, E3 run 3)."""
    maps, queries = generate_map_set(3, 6, 60, 3, min_distance_cells=30.0)

    def plans():
        seed_ompl(11)
        planner = GridPlanner(seed=11, search_iterations=300)
        out = []
        for grid, qs in zip(maps, queries):
            planner.set_map(grid)
            for sc, sr, gc_, gr in qs.tolist():
                out.append(planner.plan((sc + 0.5, sr + 0.5), (gc_ + 0.5, gr + 0.5), 5.0))
        return out
    fast = plans()
    monkeypatch.setattr(planning_core.GridSpace, '_make_checker', slowed_checker)
    slow = plans()
    assert sum(len(r.path) > 2 for r in fast) >= len(fast) // 2   # real searches, not one line
    for a, b in zip(fast, slow):
        assert (a.success, a.tier, a.reason) == (b.success, b.tier, b.reason)
        np.testing.assert_array_equal(a.path, b.path)


def test_a_search_past_the_wall_clock_cap_is_still_simplified(monkeypatch):
    """On a loaded machine the search can end after the cap; the plan must still be the
    simplified one (CI beside an experiment: the node's straight line never came)."""
    seed_ompl(5)
    monkeypatch.setattr(planning_core.GridSpace, '_make_checker',
                        lambda self: slowed_checker(self, slow_down_s=200e-6))
    planner = GridPlanner(seed=5, search_iterations=600)
    planner.set_map(np.zeros((100, 100)))
    t0 = time.perf_counter()
    result = planner.plan((10.5, 50.5), (90.5, 50.5), 0.02)
    assert time.perf_counter() - t0 > 0.02      # the cap passed during the search
    assert result.success and result.tier == 'free'
    np.testing.assert_array_equal(result.path, [[10.5, 50.5], [90.5, 50.5]])


def test_a_search_stops_at_its_iterations_or_at_the_wall_clock_cap():
    grid = corridor_map()
    few = planner_for(grid, search_iterations=1).plan((5.5, 5.5), (34.5, 34.5), LIMIT_S)
    assert not few.success and 'within 1 iterations' in few.reason
    capped = planner_for(grid, search_iterations=10**9).plan((5.5, 5.5), (34.5, 34.5), 2e-4)
    assert capped.success or 'wall-clock cap' in capped.reason
    spent = planner_for(grid, search_iterations=10**9).plan((5.5, 5.5), (34.5, 34.5), 0.0)
    assert not spent.success and 'wall-clock cap spent before the search' in spent.reason
    with pytest.raises(ValueError, match='search_iterations'):
        GridPlanner(search_iterations=0)


def test_conservative_validity_keeps_a_band_in_a_one_cell_corridor():
    traversable = np.zeros((3, 3), dtype=bool)
    traversable[1, :] = True
    valid = conservative_validity(traversable)
    # row 1 of the map covers sub-rows 4..7: sub-rows 5 and 6 (y in [1.25, 1.75)) stay valid
    assert valid[5, 4:9].all() and valid[6, 4:9].all()
    assert not valid[4].any() and not valid[7].any()


def test_segment_touching_a_blocked_corner_is_refused():
    grid = np.zeros((4, 4))
    grid[1, 1] = 1.0
    assert not gg.segment_is_clear(grid, np.array([0.5, 0.5]), np.array([3.5, 3.5]))
    assert gg.segment_is_clear(grid, np.array([0.5, 0.5]), np.array([3.5, 0.5]))


def test_generated_queries_are_solved_exactly():
    maps, queries = generate_map_set(seed=3, count=5)
    planner = GridPlanner(seed=0)
    for grid, qs in zip(maps, queries):
        planner.set_map(grid)
        for q in qs:
            result = planner.plan(q[:2] + 0.5, q[2:] + 0.5, LIMIT_S)
            assert result.success, result.reason
            assert gg.path_is_clear(grid, result.path)


@st.composite
def random_maps(draw):
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    size = draw(st.integers(8, 30))
    grid = np.where(rng.random((size, size)) < draw(st.floats(0.0, 0.45)), 1.0, 0.0)
    grid = np.where(rng.random((size, size)) < 0.2, rng.uniform(0.0, 0.99, (size, size)), grid)
    start = rng.uniform(0.0, size - 1e-6, 2)
    goal = rng.uniform(0.0, size - 1e-6, 2)
    return grid, start, goal


@settings(max_examples=60, deadline=None)
@given(random_maps())
def test_no_returned_path_touches_an_inoperable_cell(case):
    grid, start, goal = case
    result = planner_for(grid).plan(start, goal, 0.05)
    if result.success:
        assert gg.path_is_clear(grid, result.path)
        assert result.path[0] == pytest.approx(start)
        assert result.path[-1] == pytest.approx(goal)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(0.0, 12.0, allow_nan=False), min_size=4, max_size=4))
# a diagonal a rounding error from the corner (7, 3): its sliver in (6, 2) was missed once
@example([9.999999999999998, 0.0, 0.0, 9.999999999999998])
def test_segment_traversal_finds_every_cell_dense_sampling_finds(coords):
    a, b = np.array(coords[:2]), np.array(coords[2:])
    pieces, lengths, points = gg.segment_cells(a, b)
    found = {tuple(c) for c in np.vstack([pieces, points]).tolist()}
    t = np.linspace(0.0, 1.0, 20001)
    dense = {tuple(c) for c in np.floor(a + t[:, None] * (b - a)).astype(int).tolist()}
    assert dense <= found
    assert abs(lengths.sum() - np.linalg.norm(b - a)) < 1e-9


def test_failed_replan_reuses_the_last_path_only_while_it_is_still_clear():
    from paip_planner.planning_core import PlanResult, choose_path
    grid = np.zeros((20, 20))
    last = np.array([[1.5, 10.5], [18.5, 10.5]])
    fresh = PlanResult(True, path=np.array([[1.5, 10.5], [10.5, 1.5], [18.5, 10.5]]))
    failed = PlanResult(False, reason='no exact solution within 0.012 s')
    assert choose_path(fresh, last, grid)[0] is fresh.path
    path, reused = choose_path(failed, last, grid)
    assert reused and path is last
    grid[5:15, 9:11] = 1.0           # an inoperable object now lies across the last path
    assert choose_path(failed, last, grid) == (None, False)
    assert choose_path(failed, last, np.zeros((20, 20)), allow_reuse=False) == (None, False)
    assert choose_path(failed, None, grid) == (None, False)


def test_commitment_keeps_the_followed_path_unless_the_fresh_one_is_clearly_better():
    from paip_planner.planning_core import Commitment, PlanResult, choose_path
    grid = np.zeros((20, 20))
    commit = Commitment(cost_weight=10.0, improvement=0.1)
    last = np.array([[1.5, 10.5], [10.5, 16.5], [18.5, 10.5]])    # bends up, length 20.8
    # from the arm at the start: a fresh path bending down the same amount is no better
    mirrored = PlanResult(True, path=np.array([[1.5, 10.5], [10.5, 4.5], [18.5, 10.5]]))
    path, kept = choose_path(mirrored, last, grid, commitment=commit)
    assert kept and np.allclose(path, last)
    # a straight fresh path is 18 % shorter: it replaces the bent one
    straight = PlanResult(True, path=np.array([[1.5, 10.5], [18.5, 10.5]]))
    path, kept = choose_path(straight, last, grid, commitment=commit)
    assert not kept and path is straight.path
    assert choose_path(straight, last, grid, commitment=Commitment(improvement=0.2))[1]
    # the arm has moved along the last path: what is kept starts where it is
    moved = PlanResult(True, path=np.array([[6.0, 13.5], [10.5, 4.5], [18.5, 10.5]]))
    path, kept = choose_path(moved, last, grid, commitment=commit)
    assert kept and np.allclose(path, [[6.0, 13.5], [10.5, 16.5], [18.5, 10.5]])
    # followed for many cycles, the kept path never grows
    for step in range(200):
        arm = path[0] + 0.02 * (path[1] - path[0]) + np.array([0.0, 0.01 * (step % 3)])
        path, kept = choose_path(PlanResult(True, path=np.vstack([arm, moved.path[1:]])),
                                 path, grid, commitment=commit)
        assert kept and len(path) <= 3
    # another goal, or an inoperable object across the rest: the fresh path
    other_goal = PlanResult(True, path=np.array([[1.5, 10.5], [10.5, 4.5], [18.5, 3.5]]))
    assert choose_path(other_goal, last, grid, commitment=commit)[1] is False
    grid[13:16, 9:12] = 1.0
    assert choose_path(mirrored, last, grid, commitment=commit)[1] is False


def test_inflation_prices_the_cells_around_an_inoperable_object_without_blocking_them():
    from paip_planner.grid_geometry import inflate_inoperable
    from paip_planner.planning_core import GridPlanner
    grid = np.zeros((30, 30))
    grid[10:20, 10:20] = 1.0
    grid[5, 5] = 0.3
    out = inflate_inoperable(grid, 3.0, 0.9)
    assert np.all(out[15, 20:23] == 0.9) and out[15, 23] == 0.0     # 3 cells out
    assert out[22, 22] == 0.0                     # the disk, not the square: sqrt(18) > 3
    assert out[5, 5] == 0.3 and np.all(out[10:20, 10:20] == 1.0)
    assert np.all(grid[10:20, 20:23] == 0.0)      # the input is not changed
    # a goal beside the object stays reachable; a path past it keeps its distance if it can
    planner = GridPlanner(seed=0, inflation_radius_cells=3.0)
    planner.set_map(grid)
    beside = planner.plan(np.array([15.5, 2.5]), np.array([15.5, 21.5]), 0.2)
    assert beside.success
    past = planner.plan(np.array([2.5, 15.5]), np.array([27.5, 15.5]), 0.2)
    assert past.success and past.tier == 'free'
    assert np.all(planner.cost[past.path.astype(int)[:, 1], past.path.astype(int)[:, 0]] < 0.9)
