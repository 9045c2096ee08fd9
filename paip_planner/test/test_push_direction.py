"""Push re-aiming: room beyond an object, the chosen direction, and the staging intents."""
import numpy as np
import pytest
from paip_bringup.params import recorded_parameters

from paip_planner.interactive_planner_node import PARAMS as PLANNER_PARAMS
from paip_planner.motion_intent import (MOTION, PERCEPTION, UNMODELLED, UNREACHABLE,
                                        MotionIntention, PoolObject, StagingConfig)
from paip_planner.polygons import point_in_polygon
from paip_planner.push_direction import (OccupancyView, PushGeometry, PushRefusals, backed_off,
                                         choose_push, likely_extent, room_along, room_on_map,
                                         where_body_meets)

LO, HI = np.array([0.30, 0.05]), np.array([0.85, 0.60])
GEOMETRY = PushGeometry(LO, HI)


def box(cx: float, cy: float, half: float = 0.03) -> np.ndarray:
    return np.array([[cx - half, cy - half], [cx + half, cy - half],
                     [cx + half, cy + half], [cx - half, cy + half]])


def always(_xy) -> bool:
    return True


def need(metres: float):
    return lambda _direction: metres


def test_room_is_the_gap_to_the_wall_or_the_neighbour():
    against_back = box(0.55, 0.55)                       # 2 cm from the back wall (y 0.60)
    assert room_along(against_back, np.array([0.0, 1.0]), [], GEOMETRY, 0.2) == \
        pytest.approx(0.02, abs=GEOMETRY.step_m)
    assert room_along(against_back, np.array([0.0, -1.0]), [], GEOMETRY, 0.2) == 0.2
    neighbour = box(0.65, 0.55)                           # 4 cm gap on the right
    assert room_along(against_back, np.array([1.0, 0.0]), [neighbour], GEOMETRY, 0.2) == \
        pytest.approx(0.04, abs=GEOMETRY.step_m)


def test_thin_obstacle_between_samples_still_blocks():
    # a neighbour's corner poking into the path of the box's flat face: caught by the test of
    # the obstacle's vertices inside the moved footprint, not by the footprint's edge points
    wedge = np.array([[0.56, 0.40], [0.60, 0.36], [0.64, 0.40], [0.60, 0.4401]])
    room = room_along(box(0.60, 0.50), np.array([0.0, -1.0]), [wedge], GEOMETRY, 0.2)
    assert room == pytest.approx(0.0259, abs=GEOMETRY.step_m)


def test_natural_push_with_room_is_kept():
    assert choose_push(1, box(0.55, 0.30), np.array([0.55, 0.30]), np.array([0.0, 1.0]),
                       need(0.04), [], GEOMETRY, always) is None


def test_natural_push_with_room_is_kept_even_when_it_cannot_clear_within_the_cap():
    # a target behind the box: pushing it back never clears it (need inf), but nothing walls
    # the natural way in, so the arm pushes on rather than going round
    assert choose_push(1, box(0.55, 0.30), np.array([0.55, 0.30]), np.array([0.0, 1.0]),
                       need(float('inf')), [], GEOMETRY, always) is None
    # the same box 2 cm from the back wall: walled in, so it is re-aimed
    plan = choose_push(1, box(0.55, 0.55), np.array([0.55, 0.55]), np.array([0.0, 1.0]),
                       lambda d: float('inf') if d[1] > 0.5 else 0.09, [], GEOMETRY, always)
    assert plan is not None and abs(plan.direction[1]) <= 0.5


def test_box_against_back_wall_is_pushed_sideways_into_the_gap():
    host = box(0.55, 0.55)
    right_neighbour = box(0.62, 0.55)                      # 1 cm gap on the right
    plan = choose_push(1, host, np.array([0.55, 0.55]), np.array([0.0, 1.0]), need(0.09),
                       [right_neighbour], GEOMETRY, always)
    assert plan is not None and plan.natural_room_m < 0.03
    assert plan.room_m >= 0.09
    assert plan.direction[0] < -0.9          # left, along the wall, where the room is
    # staging on the right-hand face, the wrist clear of the box's rear face
    assert plan.staging[0] == pytest.approx(0.55 + 0.03 + GEOMETRY.clearance_m, abs=1e-9)


def test_a_room_of_exactly_the_push_it_needs_is_enough():
    # 2 cm to the back wall, a neighbour tight on the left, the right wall 3 cm away: only the
    # push right clears, and its room equals its need (room_along rounds it to 2.9999... cm)
    host, left_neighbour = box(0.79, 0.55), box(0.72, 0.55)
    plan = choose_push(1, host, np.array([0.79, 0.55]), np.array([0.0, 1.0]),
                       lambda d: 0.03 if d[0] > 0.99 else float('inf'), [left_neighbour],
                       GEOMETRY, always)
    assert plan is not None and plan.direction[0] > 0.99


def test_a_sideways_choice_takes_the_direction_square_to_the_natural_way():
    # 7 cm to the back wall, 10 cm needed: the push turning least goes diagonally back, the
    # sideways one straight along the wall, where the unsensed depth cannot fill the room
    host, back = box(0.55, 0.50), np.array([0.0, 1.0])
    least_turn = choose_push(1, host, np.array([0.55, 0.50]), back, need(0.10), [], GEOMETRY,
                             always)
    square = choose_push(1, host, np.array([0.55, 0.50]), back, need(0.10), [], GEOMETRY,
                         always, sideways=True)
    assert least_turn is not None and abs(least_turn.direction[1]) > 0.3
    assert square is not None and abs(square.direction[1]) < 1e-9
    assert square.room_m >= 0.10


def test_unreachable_staging_points_are_not_chosen():
    host = box(0.55, 0.55)

    def left_only(xy) -> bool:   # the planner can reach staging points left of the box only
        return xy[0] < 0.55
    plan = choose_push(1, host, np.array([0.55, 0.55]), np.array([0.0, 1.0]), need(0.09), [],
                       GEOMETRY, left_only)
    assert plan is not None and plan.staging[0] < 0.55 and plan.direction[0] > 0.9
    assert choose_push(1, host, np.array([0.55, 0.55]), np.array([0.0, 1.0]), need(0.09), [],
                       GEOMETRY, lambda _xy: False) is None


def staging_intention() -> MotionIntention:
    return MotionIntention(t_conf=0.5, perception_timeout_s=30.0,
                           staging=StagingConfig(GEOMETRY, staging_timeout_s=8.0))


# a task target the wrist reaches beside the jammed box of the perception tests (its host's
# perception push is its clearing push: test_the_target_host_is_perceived_by_its_clearing_push)
ELSEWHERE = np.array([0.70, 0.45])


def test_perception_of_a_jammed_object_goes_round_it_first():
    mi = staging_intention()
    jammed = PoolObject(7, UNMODELLED, np.array([0.55, 0.55]), box(0.55, 0.55))
    path = np.array([[0.55, 0.10], [0.55, 0.58]])
    ee = np.array([0.55, 0.40])
    first = mi.update(ELSEWHERE, path, [jammed], ee, 0.0, always)
    assert first.mode == PERCEPTION and first.object_id == 7 and first.staging
    assert np.array_equal(first.avoid, jammed.footprint)
    # beside the box (a push along the wall), not in front of it
    assert first.target[1] > 0.50 and abs(first.target[0] - 0.55) > 0.06
    # the planner's failure to reach the staging point is no proof against the task target
    assert mi.planner_verdict(first, 'no path: not connected', 0.1).staging
    # at the staging point the push itself: aimed at the object from there
    at_staging = mi.update(ELSEWHERE, path, [jammed], first.target, 2.0, always)
    assert at_staging.mode == PERCEPTION and not at_staging.staging
    assert np.allclose(at_staging.target, jammed.centroid) and at_staging.avoid is None
    # the choice is made once per object: no second staging after the push began
    again = mi.update(ELSEWHERE, path, [jammed], ee, 3.0, always)
    assert not again.staging


def test_staging_times_out_into_the_natural_push():
    mi = staging_intention()
    jammed = PoolObject(7, UNMODELLED, np.array([0.55, 0.55]), box(0.55, 0.55))
    path = np.array([[0.55, 0.10], [0.55, 0.58]])
    ee = np.array([0.55, 0.40])
    assert mi.update(ELSEWHERE, path, [jammed], ee, 0.0, always).staging
    assert mi.update(ELSEWHERE, path, [jammed], ee, 7.9, always).staging
    late = mi.update(ELSEWHERE, path, [jammed], ee, 8.1, always)
    assert not late.staging and np.allclose(late.target, jammed.centroid)


def test_target_inside_a_jammed_box_is_cleared_sideways():
    mi = staging_intention()
    target = np.array([0.55, 0.55])
    host = PoolObject(3, 2, target.copy(), box(0.55, 0.55), trace=0.1)   # modelled, operable
    ee = np.array([0.55, 0.40])
    intent = mi.update(target, np.array([ee, target]), [host], ee, 0.0, always)
    assert intent.mode == MOTION and intent.staging and intent.object_id == 3
    # from the staging point: along the line through the target, the wrist ending there, so
    # that it holds the box clear (objects spring back when let go)
    pushing = mi.update(target, np.array([ee, target]), [host], intent.target, 1.0, always)
    assert pushing.mode == MOTION and pushing.staging and pushing.avoid is None
    assert np.allclose(pushing.target, target)
    assert np.allclose(pushing.push_line_from, intent.target)
    assert intent.target[1] == pytest.approx(target[1])   # the staging point on that line
    # then MOTION to the task target itself
    done = mi.update(target, np.array([ee, target]), [host], pushing.target, 2.0, always)
    assert done.mode == MOTION and not done.staging and np.array_equal(done.target, target)


def test_box_jammed_just_behind_a_free_target_is_cleared_first():
    # target in free space 2 cm in front of a box against the back wall: the wrist cannot fit
    # there, and pushing the box the way the arm comes (towards the wall) gives no room
    mi = staging_intention()
    target = np.array([0.55, 0.50])
    blocker = PoolObject(3, 2, np.array([0.55, 0.55]), box(0.55, 0.55), trace=0.1)
    ee = np.array([0.55, 0.30])
    intent = mi.update(target, np.array([ee, target]), [blocker], ee, 0.0, always)
    assert intent.mode == MOTION and intent.staging and intent.object_id == 3
    assert abs(intent.target[0] - 0.55) > 0.08     # staging beside the box, pushed along the wall
    # a box the wrist clears anyway is left alone
    far = PoolObject(4, 2, np.array([0.55, 0.59]), box(0.55, 0.59, half=0.005), trace=0.1)
    plain = staging_intention().update(target, np.array([ee, target]), [far], ee, 0.0, always)
    assert not plain.staging and np.array_equal(plain.target, target)


def test_a_clearing_push_chosen_on_a_sliver_is_chosen_again_once_the_object_is_perceived():
    # first sensed as its front face, 1 cm deep: straight back has 10 cm of room, enough
    mi = staging_intention()
    target, ee = np.array([0.55, 0.53]), np.array([0.55, 0.30])
    sliver = np.array([[0.51, 0.49], [0.59, 0.49], [0.59, 0.50], [0.51, 0.50]])
    seen = PoolObject(3, UNMODELLED, np.array([0.55, 0.495]), sliver)
    first = mi.update(target, np.zeros((0, 2)), [seen], ee, 0.0, always)
    assert first.mode == MOTION and not first.staging
    # perceived: 10 cm deep, against the back wall: straight back jams, so it goes round
    perceived = PoolObject(3, 2, np.array([0.55, 0.54]),
                           np.array([[0.51, 0.49], [0.59, 0.49], [0.59, 0.59], [0.51, 0.59]]),
                           trace=0.1)
    again = mi.update(target, np.array([ee, target]), [perceived], ee, 1.0, always)
    assert again.mode == MOTION and again.staging and again.object_id == 3
    assert abs(again.target[0] - 0.55) > 0.08     # beside the box, to push it along the wall


def host_only_intention() -> MotionIntention:
    return MotionIntention(t_conf=0.5, perception_timeout_s=30.0,
                           staging=StagingConfig(GEOMETRY, proactive=False, proactive_host=True,
                                                 jam_recovery=False))


def test_the_target_host_is_perceived_by_its_clearing_push_sideways():
    # an unmodelled box holding the target, 2 cm off the back wall: perceiving it straight
    # back would carry it onto the wall; its first push is the clearing push along the wall
    mi = host_only_intention()
    target, ee = np.array([0.55, 0.55]), np.array([0.55, 0.40])
    path = np.array([ee, target])
    host = PoolObject(3, UNMODELLED, target.copy(), box(0.55, 0.55))
    first = mi.update(target, path, [host], ee, 0.0, always)
    assert first.mode == PERCEPTION and first.object_id == 3 and first.staging
    assert abs(first.target[0] - 0.55) > 0.08 and first.target[1] > 0.50   # beside the box
    # from the staging point, the push clears the target for the wrist
    pushing = mi.update(target, path, [host], first.target, 1.0, always)
    assert pushing.staging and pushing.avoid is None and np.allclose(pushing.target, target)
    # the push done, still unmodelled: perceived on from where the arm stands, the same way
    done = mi.update(target, path, [host], pushing.target, 2.0, always)
    assert done.mode == PERCEPTION and not done.staging
    assert np.allclose(done.target, host.centroid)


def test_a_sliver_counts_as_an_object_at_least_min_depth_deep_away_from_the_arm():
    sliver = np.array([[0.51, 0.52], [0.59, 0.52], [0.59, 0.53], [0.51, 0.53]])
    extent = likely_extent(sliver, np.array([0.0, 2.0]), 0.05)
    assert np.ptp(extent[:, 1]) == pytest.approx(0.05)
    assert extent[:, 1].min() == pytest.approx(0.52)              # nothing towards the arm
    assert np.ptp(extent[:, 0]) == pytest.approx(0.08)            # nor sideways
    deep = box(0.55, 0.50)                                        # 6 cm deep already
    assert np.array_equal(likely_extent(deep, np.array([0.0, 1.0]), 0.05), deep)
    assert np.array_equal(likely_extent(sliver, None, 0.05), sliver)
    assert np.array_equal(likely_extent(sliver, np.array([0.0, 1.0]), 0.0), sliver)


def test_going_round_a_host_sensed_as_a_sliver_avoids_its_likely_extent():
    # the host's front face only, 1 cm deep, the target 2 cm behind it and the back wall 7 cm:
    # the way to the staging point beside it must keep off the box the face belongs to
    mi = host_only_intention()
    target, ee = np.array([0.55, 0.55]), np.array([0.55, 0.40])
    sliver = np.array([[0.51, 0.52], [0.59, 0.52], [0.59, 0.53], [0.51, 0.53]])
    host = PoolObject(3, UNMODELLED, np.array([0.55, 0.525]), sliver)
    first = mi.update(target, np.array([ee, target]), [host], ee, 0.0, always)
    assert first.mode == PERCEPTION and first.staging and first.object_id == 3
    assert point_in_polygon(np.array([0.55, 0.565]), first.avoid)   # 4.5 cm behind the face
    assert not point_in_polygon(np.array([0.55, 0.575]), first.avoid)
    assert not point_in_polygon(first.target, first.avoid)         # the staging point is free
    sensed_only = MotionIntention(
        t_conf=0.5, perception_timeout_s=30.0,
        staging=StagingConfig(GEOMETRY, proactive=False, proactive_host=True,
                              jam_recovery=False, object_min_depth_m=0.0))
    plain = sensed_only.update(target, np.array([ee, target]), [host], ee, 0.0, always)
    assert plain.staging and np.array_equal(plain.avoid, sliver)


def test_a_host_seen_deeper_while_perceived_gets_its_clearing_push_then():
    # first its front face, 1 cm deep: straight back shows 10 cm of room, the natural way
    mi = host_only_intention()
    target, ee = np.array([0.55, 0.53]), np.array([0.55, 0.30])
    path = np.array([ee, target])
    sliver = np.array([[0.51, 0.49], [0.59, 0.49], [0.59, 0.50], [0.51, 0.50]])
    deep = np.array([[0.51, 0.49], [0.59, 0.49], [0.59, 0.59], [0.51, 0.59]])
    first = mi.update(target, path, [PoolObject(3, UNMODELLED, np.array([0.55, 0.495]),
                                                sliver)], ee, 0.0, always)
    assert first.mode == PERCEPTION and not first.staging
    # sensed 10 cm deep, still being perceived: against the wall, so it goes round, at the
    # next look (reconsider_s after the first)
    seen = PoolObject(3, 1, np.array([0.55, 0.54]), deep, trace=50.0)
    assert not mi.update(target, path, [seen], ee, 0.3, always).staging
    again = mi.update(target, path, [seen], ee, 0.6, always)
    assert again.mode == PERCEPTION and again.staging and again.object_id == 3
    assert abs(again.target[0] - 0.55) > 0.08     # beside the box, to push it along the wall


def test_host_only_re_aiming_leaves_other_perception_pushes_alone():
    # the same jammed box, but the target elsewhere: host_push_staging does not re-aim it
    mi = host_only_intention()
    jammed = PoolObject(7, UNMODELLED, np.array([0.55, 0.55]), box(0.55, 0.55))
    path = np.array([[0.55, 0.10], [0.55, 0.58]])
    intent = mi.update(ELSEWHERE, path, [jammed], np.array([0.55, 0.40]), 0.0, always)
    assert intent.mode == PERCEPTION and intent.object_id == 7 and not intent.staging
    # without any re-aiming the host is perceived the natural way, towards its centroid
    plain = MotionIntention(t_conf=0.5, staging=StagingConfig(GEOMETRY, proactive=False,
                                                              jam_recovery=False))
    target = np.array([0.55, 0.55])
    host = PoolObject(3, UNMODELLED, target.copy(), box(0.55, 0.55))
    natural = plain.update(target, np.array([[0.55, 0.40], target]), [host],
                           np.array([0.55, 0.40]), 0.0, always)
    assert natural.mode == PERCEPTION and not natural.staging


def test_without_staging_config_pushes_go_the_natural_way():
    mi = MotionIntention(t_conf=0.5)
    jammed = PoolObject(7, UNMODELLED, np.array([0.55, 0.55]), box(0.55, 0.55))
    intent = mi.update(np.array([0.55, 0.58]), np.array([[0.55, 0.10], [0.55, 0.58]]),
                       [jammed], np.array([0.55, 0.40]), 0.0, always)
    assert intent.mode == PERCEPTION and not intent.staging


def test_no_detour_for_a_push_that_would_jam_anyway():
    # boxed in: 0.5 cm to the back wall, 1 cm to the neighbours on either side, the arm's way
    # blocked by the wall: no direction gives the 4 cm a perception push needs
    host = box(0.55, 0.565)
    walls = [box(0.62, 0.565), box(0.48, 0.565), box(0.55, 0.485, half=0.04)]
    assert choose_push(1, host, np.array([0.55, 0.565]), np.array([0.0, 1.0]), need(0.04),
                       walls, GEOMETRY, always) is None


def sliver_and_map():
    """A box 0.50..0.60 wide, y 0.50..0.59 (1 cm off the back wall); the pool has sensed only
    its front face (y 0.50..0.52), the cost map (5 mm cells) the whole box."""
    res = 0.005
    occupied = np.zeros((110, 110), dtype=bool)          # 0.30..0.85 x 0.05..0.60
    cols = slice(int((0.50 - 0.30) / res), int((0.60 - 0.30) / res))
    rows = slice(int((0.50 - 0.05) / res), int((0.59 - 0.05) / res))
    occupied[rows, cols] = True
    view = OccupancyView(occupied, LO.copy(), res)
    sliver = np.array([[0.50, 0.50], [0.60, 0.50], [0.60, 0.52], [0.50, 0.52]])
    return view, sliver


def test_the_map_shows_the_depth_the_pool_has_not_sensed():
    view, sliver = sliver_and_map()
    own = view.object_cells(sliver)
    assert own.sum() == view.occupied.sum()                # the whole box joins its front face
    back = np.array([0.0, 1.0])
    assert room_along(sliver, back, [], GEOMETRY, 0.2) == pytest.approx(0.08, abs=0.006)
    assert room_on_map(view, own, back, GEOMETRY.step_m, 0.2) == pytest.approx(0.01, abs=0.006)
    assert room_on_map(view, own, np.array([-1.0, 0.0]), GEOMETRY.step_m, 0.3) == \
        pytest.approx(0.20, abs=0.006)                      # to the left wall at x 0.30


def test_a_push_into_the_unsensed_depth_is_re_aimed_with_the_map_only():
    view, sliver = sliver_and_map()
    through = np.array([0.55, 0.51])
    assert choose_push(1, sliver, through, np.array([0.0, 1.0]), need(0.05), [], GEOMETRY,
                       always) is None                      # the pool alone sees 8 cm of room
    plan = choose_push(1, sliver, through, np.array([0.0, 1.0]), need(0.05), [], GEOMETRY,
                       always, view=view)
    assert plan is not None and plan.natural_room_m < 0.02 and plan.room_m >= 0.05
    assert abs(plan.direction[1]) < 0.9                    # sideways, along the wall


def test_a_jammed_push_is_re_aimed_at_least_the_blocked_cone_away():
    # the pool sees 15 cm of room behind the box, so no push is re-aimed before it jams...
    host = box(0.55, 0.40)
    back = np.array([0.0, 1.0])
    assert choose_push(1, host, np.array([0.55, 0.40]), back, need(0.05), [], GEOMETRY,
                       always) is None
    # ...but once it has jammed that way, the way it jammed is known to be wrong
    plan = choose_push(1, host, np.array([0.55, 0.40]), back, need(0.05), [], GEOMETRY, always,
                       blocked_cone_rad=np.pi / 3.0)
    assert plan is not None and plan.room_m >= 0.05
    assert float(plan.direction @ back) <= np.cos(np.pi / 3.0) + 1e-9
    # the least turn that leaves the cone: 67.5 degrees of the 16 directions
    assert float(plan.direction @ back) == pytest.approx(np.cos(3.0 * np.pi / 8.0))
    # no direction outside the cone has a reachable staging point: no plan
    refusals = PushRefusals()
    assert choose_push(1, host, np.array([0.55, 0.40]), back, need(0.05), [], GEOMETRY,
                       lambda xy: xy[1] < 0.35, blocked_cone_rad=np.pi / 3.0,
                       refusals=refusals) is None
    # and it says which test bound: the five directions within 60 degrees of the jam, the
    # eleven others' staging points (all above y 0.35 but the straight-back one's, in the cone)
    assert (refusals.count('in_cone'), refusals.count('staging_unreachable')) == (5, 11)
    assert len(refusals.candidates) == GEOMETRY.directions
    assert '11 with the staging point out of reach' in refusals.describe()


def jam_scene():
    """A box holding the task target, room all round on the pool's view, the arm below it."""
    target = np.array([0.55, 0.40])
    host = PoolObject(3, 2, target.copy(), box(0.55, 0.40), trace=0.1)   # modelled, operable
    return target, host, np.array([0.55, 0.36])


def test_held_beside_the_target_the_holding_object_is_pushed_another_way():
    mi = MotionIntention(t_conf=0.5, staging=StagingConfig(GEOMETRY, proactive=False))
    target, host, ee = jam_scene()
    path = np.array([ee, target])
    plain = mi.update(target, path, [host], ee, 0.0, always)
    assert plain.mode == MOTION and not plain.staging       # not re-aimed before it jams
    plan = mi.recover_jam(np.array([0.0, 1.0]), 9.0)
    assert plan is not None and plan.object_id == 3 and plan.direction[1] <= 0.5 + 1e-9
    staging = mi.update(target, path, [host], ee, 9.0, always)
    assert staging.mode == MOTION and staging.staging and staging.object_id == 3
    assert np.allclose(staging.target, plan.staging)
    assert np.array_equal(staging.avoid, host.footprint)    # going round the object
    # at the staging point the push: along a line through the task target, ending there, so
    # the wrist holds the box clear (its spring would bring it back behind an arm that let go)
    pushing = mi.update(target, path, [host], plan.staging, 10.0, always)
    assert pushing.staging and pushing.avoid is None
    assert np.allclose(pushing.target, target)
    assert np.allclose(pushing.push_line_from, plan.staging)   # kept on its line
    d = plan.direction
    behind = target - plan.staging
    assert abs(behind[0] * d[1] - behind[1] * d[0]) < 1e-9 and float(behind @ d) > 0.0
    rear = float(np.max((target - host.footprint) @ d))            # the box's face behind it
    assert float(behind @ d) == pytest.approx(rear + GEOMETRY.clearance_m)
    done = mi.update(target, path, [host], pushing.target, 11.0, always)
    assert not done.staging and np.array_equal(done.target, target)
    # once per object: a second jam is left to the episode budget
    assert mi.recover_jam(np.array([0.0, 1.0])) is None


def test_jam_recovery_can_be_switched_off():
    target, host, ee = jam_scene()
    off = MotionIntention(t_conf=0.5, staging=StagingConfig(GEOMETRY, proactive=False,
                                                             jam_recovery=False))
    off.update(target, np.array([ee, target]), [host], ee, 0.0, always)
    assert off.recover_jam(np.array([0.0, 1.0])) is None
    bare = MotionIntention(t_conf=0.5)
    bare.update(target, np.array([ee, target]), [host], ee, 0.0, always)
    assert bare.recover_jam(np.array([0.0, 1.0])) is None


def test_a_host_found_inoperable_under_the_push_is_pushed_another_way_once():
    mi = MotionIntention(t_conf=0.5, staging=StagingConfig(GEOMETRY, proactive=False))
    target, host, ee = jam_scene()
    host.operable = False                                  # its stall verdict, pushed from below:
    host.theta = np.array([60.0, 0.0, 20.0])               # f raised to theta_max
    path = np.array([ee, target])
    staging = mi.update(target, path, [host], ee, 0.0, always)
    assert staging.mode == MOTION and staging.staging and staging.through is None
    assert np.array_equal(staging.avoid, host.footprint)
    assert float(staging.target @ np.array([0.0, 1.0])) > ee[1] - 0.1   # not back where it was
    pushing = mi.update(target, path, [host], staging.target, 1.0, always)
    assert pushing.mode == MOTION and pushing.staging
    assert np.array_equal(pushing.through, host.footprint)   # the planner may cross it now
    # the push ends and the target is still inside it (a fixed object): given up
    held = mi.update(target, path, [host], pushing.target, 2.0, always)
    assert held.mode == UNREACHABLE and 'inoperable object 3' in held.reason
    assert 'pushed another way once, the target still inside' in held.reason


@pytest.mark.parametrize('host_recovery', [True, False])
def test_host_recovery_acts_without_the_rest_of_jam_recovery(host_recovery):
    """The host's push another way is its own switch: on (the default) it acts with jam
    recovery's other half off; off, the target is given up at once."""
    mi = MotionIntention(t_conf=0.5, staging=StagingConfig(
        GEOMETRY, proactive=False, jam_recovery=False, host_recovery=host_recovery))
    target, host, ee = jam_scene()
    host.operable, host.theta = False, np.array([60.0, 0.0, 20.0])
    intent = mi.update(target, np.array([ee, target]), [host], ee, 0.0, always)
    if host_recovery:
        assert intent.mode == MOTION and intent.staging and intent.object_id == 3
    else:
        assert intent.mode == UNREACHABLE and 'host recovery' not in intent.reason
    assert mi.recover_jam(np.array([0.0, 1.0])) is None   # the held-beside half stays off


@pytest.mark.parametrize('overrides, jam, host', [
    ([], False, True),                                   # the node's defaults
    (['inoperable_host_recovery=false'], False, False),
    (['inoperable_host_recovery=false', 'jam_recovery=true'], True, True)])
def test_host_recovery_is_on_by_default_and_implied_by_jam_recovery(overrides, jam, host):
    p = recorded_parameters(PLANNER_PARAMS, {}, 'interactive_planner', overrides)
    config = StagingConfig.from_params(p, np.array([0.30, 0.05]), np.array([0.85, 0.60]))
    assert (config.jam_recovery, config.host_recovery) == (jam, host)


def test_a_host_with_no_other_push_is_given_up_saying_so():
    mi = MotionIntention(t_conf=0.5, staging=StagingConfig(GEOMETRY, proactive=False))
    target, host, ee = jam_scene()
    host.operable, host.theta = False, np.array([60.0, 0.0, 20.0])
    intent = mi.update(target, np.array([ee, target]), [host], ee, 0.0, lambda _xy: False)
    assert intent.mode == UNREACHABLE and intent.object_id == 3
    assert 'host recovery: no push with room and a reachable staging point' in intent.reason
    again = mi.update(target, np.array([ee, target]), [host], ee, 0.1, lambda _xy: False)
    assert again.reason == intent.reason     # one verdict, not a new reason every cycle


def test_a_host_found_inoperable_away_from_the_arm_is_given_up_at_once():
    mi = MotionIntention(t_conf=0.5, staging=StagingConfig(GEOMETRY, proactive=False))
    target, host, _ = jam_scene()
    host.operable, host.theta = False, np.array([60.0, 0.0, 20.0])
    far = np.array([0.40, 0.15])                           # the arm never pushed it
    intent = mi.update(target, np.array([far, target]), [host], far, 0.0, always)
    assert intent.mode == UNREACHABLE and intent.object_id == 3
    assert 'host recovery: the arm was not the one pushing it' in intent.reason


@pytest.mark.parametrize('theta', [[450.0, 10.0, 2.0], [50.0, 420.0, 20.0], None])
def test_a_host_inoperable_by_spring_or_damper_is_never_pushed_again(theta):
    # 20 N moves a k = 450 N/m object 4.4 cm: more than the 1 cm that counts as a catastrophe
    mi = MotionIntention(t_conf=0.5, staging=StagingConfig(GEOMETRY, proactive=False))
    target, host, ee = jam_scene()
    host.operable = False
    host.theta = None if theta is None else np.array(theta)
    intent = mi.update(target, np.array([ee, target]), [host], ee, 0.0, always)
    assert intent.mode == UNREACHABLE and intent.object_id == 3
    assert 'never pushed again' in intent.reason
    assert mi.recover_jam(np.array([0.0, 1.0]), 8.0) is None


def test_an_inoperable_neighbour_holding_the_wrist_is_pushed_aside():
    # the target free, 4 cm in front of a box this push proved inoperable: the wrist (5.5 cm)
    # rests on the box 8 mm short of the target (E3 objects_11 seed 2, objects_12 seed 1)
    mi = MotionIntention(t_conf=0.5, staging=StagingConfig(GEOMETRY, proactive=False))
    target, ee = np.array([0.55, 0.40]), np.array([0.55, 0.392])
    behind = PoolObject(5, 2, np.array([0.55, 0.47]), box(0.55, 0.47), trace=0.1,
                        operable=False, theta=np.array([159.0, 0.0, 20.0]))
    path = np.array([ee, target])
    assert not mi.update(target, path, [behind], ee, 0.0, always).staging
    plan = mi.recover_jam(np.array([0.0, 1.0]), 8.0)
    assert plan is not None and plan.object_id == 5 and plan.direction[1] <= 0.5 + 1e-9
    staging = mi.update(target, path, [behind], ee, 8.0, always)
    assert staging.staging and staging.through is None
    pushing = mi.update(target, path, [behind], plan.staging, 9.0, always)
    assert pushing.staging and np.array_equal(pushing.through, behind.footprint)
    # an inoperable object away from the arm is not what holds it: left alone
    far = PoolObject(6, 2, np.array([0.70, 0.40]), box(0.70, 0.40, half=0.02), trace=0.1,
                     operable=False, theta=np.array([159.0, 0.0, 20.0]))
    other = MotionIntention(t_conf=0.5, staging=StagingConfig(GEOMETRY, proactive=False))
    other.update(np.array([0.70, 0.45]), path, [far], ee, 0.0, always)
    assert other.recover_jam(np.array([0.0, 1.0]), 8.0) is None


def test_a_clearing_push_under_way_is_followed_when_its_object_leaves_the_target():
    mi = MotionIntention(t_conf=0.5, staging=StagingConfig(GEOMETRY, proactive=False))
    target, host, ee = jam_scene()
    mi.update(target, np.array([ee, target]), [host], ee, 0.0, always)
    plan = mi.recover_jam(np.array([0.0, 1.0]), 8.0)
    # the skin re-fits the footprint: on the pool's view it no longer reaches the target
    refitted = PoolObject(3, 2, np.array([0.55, 0.50]), box(0.55, 0.50), trace=0.1)
    staging = mi.update(target, np.array([ee, target]), [refitted], ee, 8.5, always)
    assert staging.staging and np.allclose(staging.target, plan.staging)


@pytest.mark.parametrize('gap_m, recovered', [(0.056, True), (0.08, False)])
def test_what_holds_the_arm_is_near_the_wrist_with_a_margin_for_the_pool(gap_m, recovered):
    # the pool's footprint of a pushed object lags it: 5.6 cm from the end effector is still
    # the object the 5.3 cm wrist rests on; 8 cm is not
    mi = MotionIntention(t_conf=0.5, staging=StagingConfig(GEOMETRY, proactive=False))
    target, host, _ = jam_scene()
    ee = np.array([0.55, 0.37 - gap_m])                     # below the box's front face
    mi.update(target, np.array([ee, target]), [host], ee, 0.0, always)
    assert (mi.recover_jam(np.array([0.0, 1.0]), 8.0) is not None) == recovered
    assert recovered or 'no object' in mi.jam_note


def test_after_a_jam_the_push_with_most_of_its_room_is_taken_when_none_has_all():
    host = box(0.55, 0.40)
    right = box(0.65, 0.40)                                 # 4 cm gap on the right
    below = np.array([[0.40, 0.30], [0.80, 0.30], [0.80, 0.34], [0.40, 0.34]])   # 3 cm below
    walls = [right, below]

    def left_staging(xy) -> bool:                           # only pushes towards +x reachable
        return xy[0] < 0.50
    back = np.array([0.0, 1.0])
    plan = choose_push(1, host, np.array([0.55, 0.40]), back, need(0.05), walls, GEOMETRY,
                       left_staging, blocked_cone_rad=np.pi / 3.0)
    assert plan is not None and plan.room_m < 0.05 and plan.room_m >= 0.6 * 0.05
    assert plan.direction[0] > 0.7
    # less than 60 % of the need: pressing on is left to the episode budget
    assert choose_push(1, host, np.array([0.55, 0.40]), back, need(0.10), walls, GEOMETRY,
                       left_staging, blocked_cone_rad=np.pi / 3.0) is None


def test_where_the_body_meets_a_polygon_is_where_it_overlaps_it():
    rng = np.random.default_rng(0)
    square = box(0.55, 0.40, 0.04)
    shadow = np.array([[-0.07, -0.09], [0.10, -0.09], [0.10, 0.07], [-0.07, 0.07]])
    kept_off = where_body_meets(square, shadow)
    for point in rng.uniform([0.30, 0.15], [0.80, 0.65], size=(400, 2)):
        body = shadow + point
        overlaps = (body[:, 0].min() < square[:, 0].max() and body[:, 0].max() > square[:, 0].min()
                    and body[:, 1].min() < square[:, 1].max()
                    and body[:, 1].max() > square[:, 1].min())
        assert point_in_polygon(point, kept_off) == overlaps


def test_a_push_backed_off_starts_on_its_line_where_it_is_out_of_the_region():
    region = box(0.50, 0.40, 0.05)
    start = backed_off(np.array([0.52, 0.40]), np.array([1.0, 0.0]), region, 0.005, 0.15)
    assert start[1] == pytest.approx(0.40) and 0.445 <= start[0] < 0.45
    assert backed_off(np.array([0.52, 0.40]), np.array([1.0, 0.0]), region, 0.005, 0.05) is None
    outside = np.array([0.60, 0.40])
    assert np.array_equal(backed_off(outside, np.array([1.0, 0.0]), region, 0.005, 0.1), outside)


def test_going_round_a_host_keeps_the_arms_body_off_it_not_only_the_wrist():
    # the sliver of the test above, with the arm's body of the iiwa (8 to 10 cm out of the
    # wrist towards +x and the entrance): the way round keeps all of it off the likely extent
    shadow = np.array([[-0.075, -0.095], [0.105, -0.095], [0.105, 0.075], [-0.075, 0.075]])
    target, ee = np.array([0.55, 0.55]), np.array([0.55, 0.40])
    sliver = np.array([[0.51, 0.52], [0.59, 0.52], [0.59, 0.53], [0.51, 0.53]])
    host = PoolObject(3, UNMODELLED, np.array([0.55, 0.525]), sliver)
    wrist_only = host_only_intention().update(target, np.array([ee, target]), [host], ee, 0.0,
                                              always)
    body = MotionIntention(t_conf=0.5, perception_timeout_s=30.0,
                           staging=StagingConfig(GEOMETRY, proactive=False, proactive_host=True,
                                                 jam_recovery=False, body_shadow=shadow))
    intent = body.update(target, np.array([ee, target]), [host], ee, 0.0, always)
    assert intent.staging and intent.object_id == 3
    extent = likely_extent(sliver, target - ee, 0.05)
    beside = np.array([0.42, 0.55])     # the wrist 9 cm left of the box, the links on it
    assert not point_in_polygon(beside, wrist_only.avoid)
    assert point_in_polygon(beside, intent.avoid)
    at_staging = shadow + intent.target
    assert not any(point_in_polygon(p, at_staging) for p in extent)
    assert not any(point_in_polygon(p, extent) for p in at_staging)
    # the same push line, started further back
    direction = (target - intent.target) / np.linalg.norm(target - intent.target)
    wrist_direction = (target - wrist_only.target) / np.linalg.norm(target - wrist_only.target)
    assert direction @ wrist_direction == pytest.approx(1.0)
    assert np.linalg.norm(target - intent.target) > np.linalg.norm(target - wrist_only.target)


def map_of(*footprints: np.ndarray, res: float = 0.005) -> OccupancyView:
    """The cost map (5 mm cells over the workspace) with the boxes' cells occupied."""
    occupied = np.zeros((110, 110), dtype=bool)
    for footprint in footprints:
        (x0, y0), (x1, y1) = footprint.min(axis=0), footprint.max(axis=0)
        occupied[int(round((y0 - LO[1]) / res)):int(round((y1 - LO[1]) / res)),
                 int(round((x0 - LO[0]) / res)):int(round((x1 - LO[0]) / res))] = True
    return OccupancyView(occupied, LO.copy(), res)


def after_perception_intention(host_after_perception: bool = True) -> MotionIntention:
    return MotionIntention(t_conf=0.5, perception_timeout_s=30.0,
                           staging=StagingConfig(GEOMETRY, proactive=False,
                                                 host_after_perception=host_after_perception,
                                                 jam_recovery=False))


def test_a_hosts_perception_push_ends_short_of_the_wall_then_its_clearing_push_goes_round():
    # a box holding the target, 7 cm off the back wall: perceived straight back, the way the
    # arm comes, not re-aimed before the first touch
    mi = after_perception_intention()
    target, ee = np.array([0.55, 0.53]), np.array([0.55, 0.42])
    path = np.array([ee, target])
    host = box(0.55, 0.50)
    first = mi.update(target, path, [PoolObject(3, UNMODELLED, np.array([0.55, 0.50]), host)],
                      ee, 0.0, always, map_of(host))
    assert first.mode == PERCEPTION and first.object_id == 3 and not first.staging
    # carried 3.5 cm back, 1 cm short of the wall: the push goes on
    nearer = box(0.55, 0.535)
    on = mi.update(target, path, [PoolObject(3, 1, np.array([0.55, 0.535]), nearer, 90.0)],
                   np.array([0.55, 0.47]), 1.0, always, map_of(nearer))
    assert on.mode == PERCEPTION and on.object_id == 3
    # 0.5 cm short: the perception ends before the box jams, and its clearing push goes
    # round it to push it along the wall
    wall = box(0.55, 0.565)
    moved = [PoolObject(3, 1, np.array([0.55, 0.565]), wall, 80.0)]
    ended = mi.update(target, path, moved, np.array([0.55, 0.50]), 2.0, always, map_of(wall))
    notes = mi.take_notes()
    assert len(notes) == 1 and 'out of room' in notes[0] and mi.settled(moved[0])
    assert ended.mode == MOTION and ended.staging and ended.object_id == 3
    assert abs(ended.target[0] - 0.55) > 0.08            # beside the box


def test_out_of_room_ends_only_a_hosts_perception_and_only_in_that_mode():
    wall = box(0.55, 0.565)
    at_it = np.array([0.55, 0.50])
    jammed = [PoolObject(3, 1, np.array([0.55, 0.565]), wall, 80.0)]
    path = np.array([at_it, [0.55, 0.58]])
    off = after_perception_intention(host_after_perception=False)
    target = np.array([0.55, 0.53])
    for mi, task_target in ((off, target), (after_perception_intention(), ELSEWHERE)):
        mi.update(task_target, path, jammed, at_it, 0.0, always, map_of(wall))
        intent = mi.update(task_target, path, jammed, at_it, 1.0, always, map_of(wall))
        assert intent.mode == PERCEPTION and intent.object_id == 3 and not intent.staging
        assert mi.perception_note == ''
    # the wrist not yet at the host: its room is no reason to end a perception not begun
    far = after_perception_intention()
    away = np.array([0.55, 0.30])
    far.update(target, np.array([away, target]), jammed, away, 0.0, always, map_of(wall))
    assert far.perception_note == '' and not far.settled(jammed[0])


def test_a_perceived_host_boxed_in_keeps_its_way_and_the_log_says_why():
    # the host 0.5 cm off the back wall between two neighbours 1 cm away: no direction with
    # a staging point inside the cabinet has the room that clears the target, so the push
    # stays the way the arm comes
    mi = after_perception_intention()

    def inside(xy) -> bool:
        return bool(np.all(xy >= LO) and np.all(xy <= HI))
    target, at_it = np.array([0.55, 0.53]), np.array([0.55, 0.50])
    host, left, right = box(0.55, 0.565), box(0.48, 0.565), box(0.62, 0.565)
    pool = [PoolObject(3, 1, np.array([0.55, 0.565]), host, 80.0),
            PoolObject(4, 1, np.array([0.48, 0.565]), left, 80.0),
            PoolObject(5, 1, np.array([0.62, 0.565]), right, 80.0)]
    view = map_of(host, left, right)
    path = np.array([at_it, target])
    mi.update(target, path, pool, at_it, 0.0, inside, view)
    intent = mi.update(target, path, pool, at_it, 1.0, inside, view)
    assert intent.mode == MOTION and not intent.staging
    notes = mi.take_notes()
    assert any('out of room' in n for n in notes)
    assert any(n.startswith('object 3, perceived, keeps the way the arm comes') and
               'too little room' in n for n in notes)
    assert mi.take_notes() == []                           # each said once
