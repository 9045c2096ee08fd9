"""Progress checking and no-go marks (paip_planner.progress)."""
import numpy as np
from paip_planner.progress import NoGoMarks, ProgressChecker, SideStep, point_ahead
from paip_planner.planning_core import GridPlanner


def test_progress_fails_only_after_the_allowance_without_movement():
    checker = ProgressChecker(required_movement_m=0.02, time_allowance_s=8.0)
    here = np.array([0.5, 0.3])
    assert checker.check(here, 0.0)
    assert checker.check(here + [0.01, 0.0], 7.9)       # 1 cm in 7.9 s: still within
    assert not checker.check(here + [0.01, 0.0], 8.1)   # held: fails once...
    assert checker.check(here + [0.01, 0.0], 9.0)       # ...and the clock restarts there
    assert checker.check(here + [0.04, 0.0], 16.5)      # moved 3 cm: progressing
    assert checker.check(here + [0.04, 0.0], 24.0)
    checker.reset()
    assert checker.check(here, 100.0)


def test_point_ahead_walks_along_the_path_from_the_projection():
    path = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]])
    np.testing.assert_allclose(point_ahead(path, np.array([4.0, 1.0]), 3.0), [7.0, 0.0])
    np.testing.assert_allclose(point_ahead(path, np.array([9.0, 0.0]), 3.0), [10.0, 2.0])
    np.testing.assert_allclose(point_ahead(path, np.array([9.0, 0.0]), 50.0), [10.0, 10.0])


def test_a_deflected_push_heads_back_onto_its_line_ahead_of_the_arm():
    # the jam-recovery push leg (interactive_planner_node._plan_push_line), world m
    a, b = np.array([0.40, 0.42]), np.array([0.55, 0.42])
    line = np.array([a, b])
    np.testing.assert_allclose(point_ahead(line, np.array([0.47, 0.37]), 0.02), [0.49, 0.42])
    np.testing.assert_allclose(point_ahead(line, np.array([0.54, 0.40]), 0.02), b)   # clamped
    np.testing.assert_allclose(point_ahead(np.array([b, b]), np.array([0.30, 0.42]), 0.02), b)


def test_a_no_go_mark_makes_the_planner_go_another_way():
    grid = np.zeros((30, 30))
    grid[0:12, 14:16] = 1.0
    grid[18:30, 14:16] = 1.0          # a wall with one way through: a gap at rows 12 to 17...
    marks = NoGoMarks(radius_cells=4.0)
    planner = GridPlanner(seed=0)
    planner.set_map(marks.apply(grid))
    start, goal = np.array([5.5, 15.0]), np.array([25.5, 15.0])
    assert planner.plan(start, goal, 0.2).success
    marks.add(np.array([15.0, 15.0]))  # ...held in the gap: marked no-go
    assert marks.version == 1 and np.all(grid[13:17, 15] == 0.0)   # the input is not changed
    planner.set_map(marks.apply(grid))
    result = planner.plan(start, goal, 0.2)
    assert not result.success and 'not connected' in result.reason
    marks.clear()
    planner.set_map(marks.apply(grid))
    assert planner.plan(start, goal, 0.2).success and marks.version == 2


def test_a_mark_that_would_reach_the_target_is_recognised():
    marks = NoGoMarks(radius_cells=3.6)       # 2 cm at 5.5 mm cells
    assert marks.covers(np.array([10.0, 10.0]), np.array([12.5, 11.0]))   # 1.4 cm away
    assert marks.covers(np.array([10.0, 10.0]), np.array([14.5, 10.0]))   # its neighbour cell
    assert not marks.covers(np.array([10.0, 10.0]), np.array([16.0, 10.0]))


def right_freer(a: np.ndarray, b: np.ndarray) -> bool:
    """The map's say in SideStep.start: the side point further right is the freer one."""
    return a[0] > b[0]


def test_a_side_step_goes_square_to_the_push_the_freer_side_first_then_alternates():
    step = SideStep(offset_m=0.04, duration_s=3.0, max_steps=3)
    ee, task = np.array([0.50, 0.36]), np.array([0.50, 0.40])      # pressing along +y
    first = step.start(ee, task, 10.0, right_freer)
    np.testing.assert_allclose(first, [0.54, 0.40])                 # square, the freer side
    assert step.active(ee, 12.9) and not step.active(ee, 13.0)      # its time is up at 3 s
    np.testing.assert_allclose(step.start(ee, task, 20.0, right_freer), [0.46, 0.40])
    assert not step.active(np.array([0.465, 0.40]), 20.5)           # reached: over early
    np.testing.assert_allclose(step.start(ee, task, 30.0), [0.54, 0.40])
    assert step.start(ee, task, 40.0) is None                       # max_steps taken
    step.reset()                                                    # a new task target
    np.testing.assert_allclose(step.start(ee, task, 50.0), [0.46, 0.40])   # left: no map


def test_a_side_the_planner_may_not_go_to_is_passed_over_for_the_other():
    ee, task = np.array([0.50, 0.36]), np.array([0.50, 0.40])

    def left_only(xy: np.ndarray) -> bool:                          # a wall on the right
        return xy[0] < 0.5
    step = SideStep(offset_m=0.04, max_steps=4)
    np.testing.assert_allclose(step.start(ee, task, 0.0, right_freer, left_only), [0.46, 0.40])
    np.testing.assert_allclose(step.start(ee, task, 5.0, right_freer, left_only), [0.46, 0.40])
    assert step.start(ee, task, 9.0, right_freer, lambda xy: False) is None
    assert step.steps == 2                                          # a refused step is none


def test_no_side_step_when_off_or_at_the_target():
    task = np.array([0.50, 0.40])
    assert SideStep(offset_m=0.0).start(task - [0.0, 0.02], task, 0.0) is None
    assert SideStep(max_steps=0).start(task - [0.0, 0.02], task, 0.0) is None
    assert SideStep().start(task, task, 0.0) is None                # no push to turn
    assert not SideStep().active(task, 0.0)
