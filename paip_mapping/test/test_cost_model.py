"""Cost values at their boundaries and the cost model's rules (eq. 5)."""
import math

import numpy as np
import pytest

from paip_mapping import cost_values as cv
from paip_mapping.cost_model import (CostModelSettings, GridGeometry, PoolObject, StampGuard,
                                     build_cost_map)

GEOMETRY = GridGeometry(0.30, 0.05, 0.0055, 100, 100)
MODELLED, ESTIMATING, UNMODELLED = 2, 1, 0


@pytest.mark.parametrize('d, value', [
    (0.0, 1), (0.5, 50), (0.9999, 99), (1.0, 100), (1.5, 100), (-0.2, 1)])
def test_cost_from_d_at_the_boundaries(d, value):
    assert cv.cost_from_d(d) == value


def test_cost_values_table():
    assert (cv.FREE, cv.OPERABLE_MIN, cv.OPERABLE_MAX, cv.INOPERABLE, cv.UNKNOWN) == (
        0, 1, 99, 100, -1)
    assert cv.d_from_cost(cv.FREE) == 0.0 and cv.d_from_cost(cv.INOPERABLE) == 1.0
    assert math.isnan(cv.d_from_cost(cv.UNKNOWN))
    for value in (1, 20, 99):
        assert cv.cost_from_d(cv.d_from_cost(value)) == value
    with pytest.raises(ValueError):
        cv.cost_from_d(float('nan'))


@pytest.mark.parametrize('theta, d', [
    ((0.0, 0.0, 0.0), 0.0),
    ((200.0, 200.0, 10.0), 0.5),
    ((399.9, 0.0, 0.0), 399.9 / 1200),
    ((400.0, 0.0, 0.0), 1.0),           # one component at its limit: inoperable
    ((0.0, 0.0, 25.0), 1.0),
    ((-10.0, 40.0, 2.0), (0.1 + 0.1) / 3),  # a negative estimate counts as 0
])
def test_operational_cost_d(theta, d):
    assert cv.operational_cost(np.array(theta)) == pytest.approx(d)


def box(object_id, cols, rows, theta=(40.0, 40.0, 2.0), state=MODELLED, operable=True):
    """Pool object covering the cell ranges [c0, c1) x [r0, r1)."""
    (c0, c1), (r0, r1) = cols, rows
    g = GEOMETRY
    xy = np.array([[c0, r0], [c1, r0], [c1, r1], [c0, r1]], float) * g.resolution
    xy += [g.origin_x, g.origin_y]
    return PoolObject(object_id, xy, np.array(theta), state, operable)


def blank():
    return np.full((100, 100), -1, np.int8), np.zeros((100, 100), np.float32)


def test_unseen_unpredicted_cells_are_free_or_unknown_as_configured():
    observed, predicted = blank()
    observed[:5] = 0
    assert np.all(build_cost_map(observed, predicted, [], GEOMETRY).cost == cv.FREE)
    cost = build_cost_map(observed, predicted, [], GEOMETRY,
                          CostModelSettings(unseen_free_as_unknown=True)).cost
    assert np.all(cost[:5] == cv.FREE) and np.all(cost[5:] == cv.UNKNOWN)


def test_object_cells_take_the_objects_cost_and_its_predicted_continuation_too():
    observed, predicted = blank()
    predicted[20:40, 20:30] = 0.9       # the network completes the object behind its footprint
    obj = box(7, (20, 30), (20, 25), theta=(200.0, 200.0, 10.0))   # D = 0.5
    result = build_cost_map(observed, predicted, [obj], GEOMETRY)
    assert result.object_costs == {7: 50}
    assert np.all(result.cost[20:40, 20:30] == 50)
    assert np.all(result.cost[40:, :] == cv.FREE) and np.all(result.cost[:20] == cv.FREE)


def test_inoperable_and_unmodelled_objects():
    observed, predicted = blank()
    fixed = box(1, (10, 20), (10, 20), operable=False)
    unknown = box(2, (50, 60), (10, 20), state=UNMODELLED)
    at_limit = box(3, (70, 80), (10, 20), theta=(10.0, 10.0, 20.0), operable=False)
    settings = CostModelSettings(unmodelled_prior_d=0.25)
    cost = build_cost_map(observed, predicted, [fixed, unknown, at_limit], GEOMETRY,
                          settings).cost
    assert np.all(cost[10:20, 10:20] == cv.INOPERABLE)
    assert np.all(cost[10:20, 50:60] == cv.cost_from_d(0.25))
    assert np.all(cost[10:20, 70:80] == cv.INOPERABLE)


def test_a_young_estimate_past_a_limit_stays_operable_while_the_pool_says_so():
    """The pool's verdict rules (E3 objects_13 seed 7: k 643 N/m from 7 pairs, still operable).

    The map had made such an object 100 on its own, and the planner gave the task up as
    UNREACHABLE with the target inside it; once perception proves it inoperable, it is 100.
    """
    observed, predicted = blank()
    young = box(1, (10, 20), (10, 20), theta=(643.0, 0.0, 4.1), state=ESTIMATING)
    proven = box(2, (50, 60), (10, 20), theta=(643.0, 0.0, 4.1), state=ESTIMATING,
                 operable=False)
    cost = build_cost_map(observed, predicted, [young, proven], GEOMETRY).cost
    assert np.all(cost[10:20, 10:20] == cv.cost_from_d((1.0 + 0.0 + 4.1 / 20.0) / 3.0))
    assert np.all(cost[10:20, 10:20] < cv.INOPERABLE)
    assert np.all(cost[10:20, 50:60] == cv.INOPERABLE)


def test_predicted_occupancy_far_from_every_object_is_an_unmodelled_object():
    observed, predicted = blank()
    predicted[60:70, 60:70] = 0.8
    predicted[60:70, 10:20] = 0.4       # below the threshold: free
    cost = build_cost_map(observed, predicted, [box(1, (10, 20), (10, 20))], GEOMETRY,
                          CostModelSettings(unmodelled_prior_d=0.5)).cost
    assert np.all(cost[60:70, 60:70] == 50)
    assert np.all(cost[60:70, 10:20] == cv.FREE)


def test_seen_cells_are_trusted_over_the_prediction():
    observed, predicted = blank()
    predicted[30:40, 30:40] = 1.0
    observed[30:35, 30:40] = 0          # seen free although predicted occupied
    observed[80, 80] = 100              # seen surface although predicted free
    cost = build_cost_map(observed, predicted, [], GEOMETRY).cost
    assert np.all(cost[30:35, 30:40] == cv.FREE)
    assert np.all(cost[35:40, 30:40] == 50)
    assert cost[80, 80] == 50


def test_where_two_objects_reach_one_blob_the_higher_cost_wins():
    observed, predicted = blank()
    predicted[10:20, 10:40] = 1.0       # one blob joining both footprints
    cheap = box(1, (10, 15), (10, 20), theta=(0.0, 0.0, 0.0))
    costly = box(2, (35, 40), (10, 20), theta=(300.0, 300.0, 15.0))
    cost = build_cost_map(observed, predicted, [cheap, costly], GEOMETRY).cost
    assert cost[15, 12] == 1 and cost[15, 37] == cv.cost_from_d(0.75)
    assert set(np.unique(cost[10:20, 10:40])) == {1, cv.cost_from_d(0.75)}


def test_stamp_guard_refuses_out_of_order_and_accepts_a_restart():
    guard = StampGuard(restart_jump_s=1.0)
    assert [guard.check(t) for t in (5.0, 5.0, 5.5, 5.2, float('nan'), 0.1, 0.2)] == [
        'ok', 'ok', 'ok', 'out_of_order', 'bad_stamp', 'time_reset', 'ok']
