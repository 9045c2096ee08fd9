"""Motion intention: perceive unmodelled objects on the path, then return to the task."""
import numpy as np
from hypothesis import given, settings, strategies as st

from paip_planner.motion_intent import (
    ESTIMATING, MODELLED, MOTION, PERCEPTION, UNMODELLED, UNREACHABLE, MotionIntention,
    PoolObject, point_in_polygon, polyline_polygon_distance)
from paip_planner.polygons import box_distance

TARGET = np.array([0.8, 0.5])
PATH = np.array([[0.35, 0.10], [0.8, 0.5]])


def box(cx: float, cy: float, half: float = 0.02) -> np.ndarray:
    return np.array([[cx - half, cy - half], [cx + half, cy - half],
                     [cx + half, cy + half], [cx - half, cy + half]])


def obj(oid, state, cx, cy, trace=1.0, operable=True):
    return PoolObject(oid, state, np.array([cx, cy]), box(cx, cy), trace, operable)


def on_path_point(f: float) -> tuple[float, float]:
    p = PATH[0] + f * (PATH[1] - PATH[0])
    return float(p[0]), float(p[1])


def test_geometry_helpers():
    square = box(0.5, 0.5)
    assert point_in_polygon(np.array([0.5, 0.5]), square)
    assert not point_in_polygon(np.array([0.6, 0.5]), square)
    crossing = np.array([[0.4, 0.5], [0.6, 0.5]])
    assert polyline_polygon_distance(crossing, square) == 0.0
    assert abs(polyline_polygon_distance(np.array([[0.4, 0.6], [0.6, 0.6]]), square)
               - 0.08) < 1e-9


coordinate = st.floats(-1.0, 1.0, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(coordinate, coordinate), min_size=3, max_size=8),
       st.tuples(coordinate, coordinate))
def test_the_bounding_box_distance_never_exceeds_the_polygon_distance(vertices, point):
    # near_target skips the exact distance wherever the box one is already too far
    polygon, p = np.array(vertices), np.array(point)
    assert box_distance(p, polygon) <= polyline_polygon_distance(p[None, :], polygon) + 1e-12


def test_no_objects_heads_for_task():
    intent = MotionIntention(t_conf=0.5).update(TARGET, PATH, [])
    assert intent.mode == MOTION and np.allclose(intent.target, TARGET)


def test_unmodelled_on_path_is_perceived_until_modelled_then_task_again():
    mi = MotionIntention(t_conf=0.5)
    cx, cy = on_path_point(0.5)
    pool = [obj(7, UNMODELLED, cx, cy), obj(8, UNMODELLED, 0.35, 0.55)]  # 8 is off the path
    intent = mi.update(TARGET, PATH, pool)
    assert intent.mode == PERCEPTION and intent.object_id == 7
    assert np.allclose(intent.target, [cx, cy])
    # while estimating (trace above T_conf) it stays, even if the path moved away from it
    pool[0] = obj(7, ESTIMATING, cx, cy, trace=2.0)
    assert mi.update(TARGET, np.array([[0.35, 0.1], [0.35, 0.3]]), pool).object_id == 7
    # Tr(P) <= T_conf counts as modelled even before the pool flips the state
    pool[0] = obj(7, ESTIMATING, cx, cy, trace=0.4)
    assert mi.update(TARGET, PATH, pool).mode == MOTION
    pool[0] = obj(7, MODELLED, cx, cy, trace=0.1)
    intent = mi.update(TARGET, PATH, pool)
    assert intent.mode == MOTION and np.allclose(intent.target, TARGET)


def test_nearest_unmodelled_object_on_path_first():
    a, b = on_path_point(0.8), on_path_point(0.2)
    pool = [obj(1, UNMODELLED, *a), obj(2, UNMODELLED, *b)]
    assert MotionIntention(0.5).update(TARGET, PATH, pool, ee_xy=PATH[0]).object_id == 2


def test_target_in_inoperable_object_is_unreachable_in_operable_reachable():
    pool = [obj(3, MODELLED, *TARGET, trace=0.1, operable=False)]
    intent = MotionIntention(0.5).update(TARGET, PATH, pool)
    assert intent.mode == UNREACHABLE and '3' in intent.reason
    pool = [obj(3, MODELLED, *TARGET, trace=0.1, operable=True)]
    intent = MotionIntention(0.5).update(TARGET, PATH, pool)
    assert intent.mode == MOTION and 'push' in intent.reason


def test_planner_proof_of_unreachability():
    intention = MotionIntention(0.5)
    intent = intention.update(TARGET, PATH, [])
    verdict = intention.planner_verdict(intent, 'no path: start and goal are not connected')
    assert verdict.mode == UNREACHABLE
    timeout = intention.planner_verdict(intent, 'no exact solution within 0.01 s')
    assert timeout.mode == MOTION and not timeout.approach


def test_a_map_based_proof_must_hold_before_the_target_is_given_up():
    intention = MotionIntention(0.5, unreachable_confirm_s=3.0)
    intent = intention.update(TARGET, PATH, [])
    first = intention.planner_verdict(intent, 'goal in an inoperable cell', now_s=10.0)
    assert first.mode == MOTION and first.approach
    assert intention.planner_verdict(intent, 'goal in an inoperable cell', 12.9).approach
    # a path found in between restarts the clock
    assert intention.planner_verdict(intent, '', 13.0).mode == MOTION
    again = intention.planner_verdict(intent, 'goal in an inoperable cell', 13.5)
    assert again.mode == MOTION and again.approach
    given_up = intention.planner_verdict(intent, 'goal in an inoperable cell', 16.5)
    assert given_up.mode == UNREACHABLE and '3.0 s' in given_up.reason
    # outside the map nothing the skin learns can help: at once
    outside = intention.planner_verdict(intent, 'goal outside the map', 17.0)
    assert outside.mode == UNREACHABLE


def test_a_new_task_target_gets_its_own_confirmation_clock():
    intention = MotionIntention(0.5, unreachable_confirm_s=3.0)
    intent = intention.update(TARGET, PATH, [])
    intention.planner_verdict(intent, 'goal in an inoperable cell', now_s=0.0)
    other = intention.update(TARGET + 0.05, PATH, [])
    assert intention.planner_verdict(other, 'goal in an inoperable cell', 4.0).approach


def test_config_file_sets_exactly_the_declared_parameters():
    import pathlib

    import yaml

    from paip_planner.interactive_planner_node import PARAMS
    config = pathlib.Path(__file__).resolve().parents[1] / 'config' / 'paip_planner.yaml'
    values = yaml.safe_load(config.read_text())['/**']['ros__parameters']
    specs = {spec.name: spec for spec in PARAMS}
    assert set(values) == set(specs)
    for name, value in values.items():
        assert type(value) is type(specs[name].default), name
        if specs[name].min is not None:
            assert specs[name].min <= value <= specs[name].max, name


def test_inoperable_estimate_is_never_perceived_again():
    """Perceiving pushes; an object already found inoperable must be avoided, not pushed."""
    mi = MotionIntention(t_conf=0.5)
    cx, cy = on_path_point(0.5)
    pool = [obj(7, ESTIMATING, cx, cy, trace=50.0)]
    assert mi.update(TARGET, PATH, pool).mode == PERCEPTION
    pool = [obj(7, ESTIMATING, cx, cy, trace=50.0, operable=False)]
    intent = mi.update(TARGET, PATH, pool)
    assert intent.mode == MOTION and np.allclose(intent.target, TARGET)


def test_perception_times_out_on_sim_time_and_is_not_restarted():
    """A jammed object never converges: after the limit the arm returns to the task."""
    mi = MotionIntention(t_conf=0.5, perception_timeout_s=10.0)
    cx, cy = on_path_point(0.5)
    pool = [obj(7, ESTIMATING, cx, cy, trace=50.0)]
    assert mi.update(TARGET, PATH, pool, now_s=100.0).mode == PERCEPTION
    assert mi.update(TARGET, PATH, pool, now_s=109.9).mode == PERCEPTION
    assert mi.update(TARGET, PATH, pool, now_s=110.1).mode == MOTION
    assert mi.update(TARGET, PATH, pool, now_s=111.0).mode == MOTION
    # another unsettled object on the path is still perceived
    other = on_path_point(0.3)
    pool.append(obj(8, UNMODELLED, *other))
    intent = mi.update(TARGET, PATH, pool, now_s=112.0)
    assert intent.mode == PERCEPTION and intent.object_id == 8


def test_perception_push_ends_once_the_object_has_moved_the_push_length():
    """The push follows the centroid wherever the object slides: it stops after 4 cm of it.

    Counted from where this perception began: an object pushed before (by a motion that met
    it) has its full 4 cm still to go.
    """
    mi = MotionIntention(t_conf=0.5, perception_push_max_m=0.04)
    cx, cy = on_path_point(0.5)

    def pool(dx, dy):
        o = obj(7, ESTIMATING, cx, cy, trace=50.0)
        o.displacement = np.array([dx, dy])
        return [o]

    assert mi.update(TARGET, PATH, pool(0.0, 0.10), now_s=1.0).mode == PERCEPTION
    assert mi.update(TARGET, PATH, pool(-0.03, 0.125), now_s=2.0).mode == PERCEPTION
    assert mi.perception_note == ''
    intent = mi.update(TARGET, PATH, pool(-0.03, 0.128), now_s=3.0)   # 4.1 cm from the start
    assert intent.mode == MOTION and np.allclose(intent.target, TARGET)
    assert 'object 7 ended, pushed 4.1 cm' in mi.perception_note
    assert mi.update(TARGET, PATH, pool(0.0, 0.10), now_s=4.0).mode == MOTION


def test_without_a_push_length_perception_runs_until_t_conf():
    """perception_push_max_m 0 is the paper's rule alone: Tr(P) <= T_conf (or the time-out)."""
    mi = MotionIntention(t_conf=0.5)
    cx, cy = on_path_point(0.5)
    moved = obj(7, ESTIMATING, cx, cy, trace=50.0)
    assert mi.update(TARGET, PATH, [moved], now_s=1.0).mode == PERCEPTION
    moved.displacement = np.array([0.0, 0.5])
    assert mi.update(TARGET, PATH, [moved], now_s=2.0).mode == PERCEPTION
    moved.trace = 0.4
    assert mi.update(TARGET, PATH, [moved], now_s=3.0).mode == MOTION


def stalled_mi(stall_s=4.0):
    return MotionIntention(t_conf=0.5, perception_timeout_s=15.0, perception_stall_s=stall_s,
                           perception_stall_gain=0.2, perception_reach_m=0.07)


def test_perception_ends_when_tr_p_stalls_with_the_wrist_at_the_object():
    """Force without motion found in 4 s, not 15: Tr(P) hardly falls with the wrist there."""
    mi = stalled_mi()
    cx, cy = on_path_point(0.5)
    jammed = obj(7, ESTIMATING, cx, cy, trace=600.0)
    at_it = np.array([cx, cy - 0.075])        # the control point, 5.5 cm from the face
    assert mi.update(TARGET, PATH, [jammed], ee_xy=at_it, now_s=10.0).mode == PERCEPTION
    for t in np.arange(10.02, 14.0, 0.02):
        jammed.trace = 600.0 - 10.0 * (t - 10.0)   # falls, but by far less than 20 % in 4 s
        assert mi.update(TARGET, PATH, [jammed], ee_xy=at_it, now_s=t).mode == PERCEPTION
    intent = mi.update(TARGET, PATH, [jammed], ee_xy=at_it, now_s=14.05)
    assert intent.mode == MOTION
    assert 'object 7 ended, stalled' in mi.perception_note
    assert mi.update(TARGET, PATH, [jammed], ee_xy=at_it, now_s=15.0).mode == MOTION


def test_a_falling_tr_p_or_the_way_to_the_object_does_not_stall_perception():
    mi = stalled_mi()
    cx, cy = on_path_point(0.5)
    learning = obj(7, ESTIMATING, cx, cy, trace=600.0)
    far = np.array([cx, cy - 0.20])
    for t in np.arange(0.0, 8.0, 0.05):          # 8 s on the way there, Tr(P) unchanged
        assert mi.update(TARGET, PATH, [learning], ee_xy=far, now_s=t).mode == PERCEPTION
    at_it = np.array([cx, cy - 0.07])
    for t in np.arange(8.0, 14.0, 0.05):         # at it, Tr(P) halves every 2 s
        learning.trace = 600.0 * 0.5 ** ((t - 8.0) / 2.0)
        assert mi.update(TARGET, PATH, [learning], ee_xy=at_it, now_s=t).mode == PERCEPTION
    assert mi.perception_note == ''


def test_an_object_the_wrist_stands_in_untouched_ends_its_perception():
    """A proximity-only object at the control point itself: no sample comes, Tr(P) stays."""
    mi = stalled_mi(stall_s=2.0)
    cx, cy = on_path_point(0.5)
    phantom = obj(7, ESTIMATING, cx, cy, trace=3.2e5)
    inside = np.array([cx + 0.003, cy])
    for t in (0.0, 0.02, 1.0, 2.0):   # chosen at 0 s, the stall clock from the next cycle
        assert mi.update(TARGET, PATH, [phantom], ee_xy=inside, now_s=t).mode == PERCEPTION
    assert mi.update(TARGET, PATH, [phantom], ee_xy=inside, now_s=2.05).mode == MOTION


def test_without_a_stall_time_only_the_time_out_ends_a_stalled_perception():
    mi = stalled_mi(stall_s=0.0)
    cx, cy = on_path_point(0.5)
    jammed = obj(7, ESTIMATING, cx, cy, trace=600.0)
    at_it = np.array([cx, cy - 0.07])
    for t in np.arange(0.0, 14.9, 0.1):
        assert mi.update(TARGET, PATH, [jammed], ee_xy=at_it, now_s=t).mode == PERCEPTION
    assert mi.update(TARGET, PATH, [jammed], ee_xy=at_it, now_s=15.1).mode == MOTION
