"""Bad input is dropped with a reason, never raised."""
import math

import numpy as np
import pytest

from paip_perception.input_checks import (EXPECTED_DROPS, StampGuard, check_ee, check_proximity,
                                          check_tactile)
from paip_perception.workspace import Workspace

WS = Workspace()


def rays(n=4):
    origins = np.tile([0.5, 0.2, 0.1], n)
    dirs = np.tile([0.0, 1.0, 0.0], n)
    return list(range(n)), origins, dirs, np.full(n, 0.03)


def test_valid_scan_passes():
    ids, o, d, r = rays()
    scan, reasons = check_proximity(1.0, ids, o, d, r, 0.002, 0.05, WS)
    assert scan is not None and len(scan.ranges) == 4 and scan.hit.all() and not reasons


def test_mismatched_lengths_drop_the_message():
    ids, o, d, r = rays()
    scan, reasons = check_proximity(1.0, ids, o[:-1], d, r, 0.002, 0.05, WS)
    assert scan is None and reasons['mismatched_lengths'] == 1


def test_nan_inf_and_far_rays_are_dropped_individually():
    ids, o, d, r = rays()
    r[0] = math.nan
    d[3] = math.inf
    o[6] = 5.0          # ray 2 starts 4.5 m away from the workspace
    scan, reasons = check_proximity(1.0, ids, o, d, r, 0.002, 0.05, WS)
    assert len(scan.ranges) == 1
    assert reasons['nan_or_inf'] == 2 and reasons['out_of_workspace'] == 1


def test_hits_outside_workspace_are_not_hits():
    ids, o, d, r = rays(1)
    o[1] = 0.59          # hit at y = 0.62, beyond the back of the workspace
    scan, reasons = check_proximity(1.0, ids, o, d, r, 0.002, 0.05, WS)
    assert not scan.hit.any() and reasons['hit_out_of_workspace'] == 1


def test_readings_below_min_range_are_expected_drops_and_others_are_faults():
    """Below min_range: dropped as the contract foresees; negative or beyond max: a fault."""
    ids, o, d, r = rays(4)
    r[0] = 0.0        # the skin unit presses on an object
    r[1] = 0.001      # closer than min_range
    r[2] = -0.01      # nonsense
    r[3] = 0.2        # beyond max_range
    scan, reasons = check_proximity(1.0, ids, o, d, r, 0.002, 0.05, WS)
    assert len(scan.ranges) == 0
    assert reasons == {'below_min_range': 2, 'range_out_of_limits': 2}
    assert 'below_min_range' in EXPECTED_DROPS and 'range_out_of_limits' not in EXPECTED_DROPS


def test_stamp_guard():
    g = StampGuard(restart_jump_s=1.0)
    assert g.check(5.0) == 'ok' and g.check(5.0) == 'ok'
    assert g.check(4.9) == 'out_of_order'
    assert g.check(0.1) == 'time_reset' and g.check(0.2) == 'ok'
    assert g.check(math.nan) == 'bad_stamp'


def test_stamp_guard_counts_frames_missing_between_stamps():
    """A 120 Hz stream with frames 3, 4 and 7 lost: 3 missed of 10 sent."""
    g = StampGuard(restart_jump_s=1.0)
    for step in (0, 1, 2, 5, 6, 8, 9):
        assert g.check(10.0 + step / 120.0) == 'ok'
    assert (g.accepted, g.missed) == (7, 3)
    assert g.period_s == pytest.approx(1.0 / 120.0)
    assert g.check(10.0 + 9 / 120.0) == 'ok' and g.missed == 3       # a repeated stamp
    assert g.check(0.0) == 'time_reset' and g.check(1 / 120.0) == 'ok'
    assert (g.accepted, g.missed) == (10, 3)                         # a restart is no loss


def test_tactile_checks():
    good = (1, True, [0.5, 0.3, 0.1], [0.0, -1.0, 0.0], 3.0)
    elements = [good, (2, True, [math.nan, 0.3, 0.1], [0, -1, 0], 3.0),
                (3, True, [0.5, 0.3, 0.1], [0, -1, 0], -1.0),
                (4, True, [0.5, 0.3], [0, -1, 0], 1.0),
                (5, True, [3.0, 0.3, 0.1], [0, -1, 0], 1.0),
                (6, False, [0, 0, 0], [0, 0, 0], 0.0)]
    frame, reasons = check_tactile(1.0, elements, WS)
    assert [c.unit_id for c in frame.contacts] == [1]
    assert reasons == {'nan_or_inf': 1, 'force_out_of_range': 1, 'mismatched_lengths': 1,
                       'out_of_workspace': 1}


def test_ee_checks():
    assert check_ee(1.0, [0.5, 0.2, 0.1], [0, 0, 0])[0] is not None
    assert check_ee(1.0, [0.5, math.nan, 0.1], [0, 0, 0])[1]['nan_or_inf'] == 1
    assert check_ee(1.0, [0.5, 0.2], [0, 0, 0])[1]['mismatched_lengths'] == 1
