"""Skin frames paired with the arm state of their own instant, however the streams interleave."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from paip_perception.frames import ContactReading, EeState, TactileFrame
from paip_perception.interaction import InteractionConfig
from paip_perception.perception_core import PerceptionCore
from paip_perception.stamped_history import StampedHistory
from paip_perception.workspace import Workspace

RATE_HZ = 240.0
THETA = (120.0, 15.0, 3.0)   # k N/m, c N s/m, f N


@settings(max_examples=200, deadline=None)
@given(st.lists(st.integers(0, 400), min_size=1, max_size=60, unique=True),
       st.integers(-10, 420))
def test_at_gives_the_newest_item_not_after_the_stamp(steps, query):
    history = StampedHistory(horizon_s=10.0)
    steps = sorted(steps)
    for step in steps:
        history.add(step / RATE_HZ, step)
    not_after = [s for s in steps if s <= query]
    assert history.at(query / RATE_HZ) == (not_after[-1] if not_after else steps[0])
    assert history.latest == steps[-1]


def test_the_horizon_and_a_restart_forget_old_states():
    history = StampedHistory(horizon_s=0.5)
    for step in range(240):
        history.add(step / RATE_HZ, step)
    assert len(history) == 121                    # 0.5 s at 240 Hz, both ends kept
    assert history.at(0.0) == 239 - 120           # older than kept: the oldest kept
    history.add(0.1, 'restart')                   # time went back: a new episode
    assert len(history) == 1 and history.at(0.5) == 'restart'
    with pytest.raises(ValueError):
        StampedHistory(horizon_s=0.0)


def pushed_box_streams(seconds=3.0, face_y=0.30, x=0.5):
    """EE states and skin frames of a push (+y) on a box whose force is THETA's model."""
    t = np.arange(1, int(seconds * RATE_HZ) + 1) / RATE_HZ
    speeds = 0.02 + 0.015 * np.sin(2 * np.pi * t)
    y = 0.29 + np.cumsum(speeds) / RATE_HZ
    ees, frames = [], []
    for ti, yi, v in zip(t, y, speeds):
        ees.append(EeState(float(ti), np.array([x, yi, 0.1]), np.array([0.0, v, 0.0])))
        contacts = []
        if yi >= face_y:
            dx = yi - face_y
            force = THETA[0] * dx + THETA[1] * v + THETA[2] * np.sign(v)
            contacts = [ContactReading(3, np.array([x, yi, 0.1]), np.array([0.0, -1.0, 0.0]),
                                       float(force))]
        frames.append(TactileFrame(float(ti), contacts))
    return ees, frames


def estimate(arm_lead_frames: int) -> np.ndarray:
    """theta from the EE twist, with the arm's stream handled arm_lead_frames ahead of the skin.

    That is what a node that has fallen behind does: rclpy's executor empties the 240 Hz
    arm-state queue faster than the skin's, so a skin frame meets later arm states.
    """
    core = PerceptionCore(Workspace(), interaction_config=InteractionConfig(
        velocity_source='ee_twist'))
    ees, frames = pushed_box_streams()
    for i, frame in enumerate(frames):
        for ee in ees[i:i + arm_lead_frames + 1]:
            if ee.stamp_s > (core.latest_ee.stamp_s if core.latest_ee else -1.0):
                core.on_ee(ee)
        core.on_tactile(frame)
    (obj,) = core.pool.sorted_objects()
    return np.asarray(obj.estimator.theta)


def test_theta_does_not_depend_on_how_far_the_arm_stream_runs_ahead():
    in_order = estimate(0)
    np.testing.assert_allclose(in_order, THETA, rtol=0.05)
    # 48 frames (0.2 s) ahead: paired with the latest state, the speed (and so c and f)
    # would come from 0.2 s later in the push's 1 Hz speed swing
    np.testing.assert_allclose(estimate(48), in_order, rtol=1e-9)
