"""Memory pool clustering, interaction pairs, pushed objects moving, and the observed grid."""
import numpy as np
from hypothesis import given, settings, strategies as st

from paip_perception.frames import ContactReading, EeState, ProximityScan, TactileFrame
from paip_perception.memory_pool import (ESTIMATING, MODELLED, UNMODELLED, MemoryPool,
                                         PoolConfig)
from paip_perception.observed_grid import FREE, SURFACE, UNSEEN, ObservedGrid
from paip_perception.perception_core import PerceptionCore
from paip_perception.workspace import Workspace

WS = Workspace()


def scan_at(points_xy, origin_xy, stamp=0.0, max_range=0.05, z=0.1):
    """Rays from origin_xy towards each point, hitting it (if within range)."""
    pts = np.asarray(points_xy, float)
    o = np.array([origin_xy[0], origin_xy[1], z])
    d = np.column_stack([pts - o[:2], np.zeros(len(pts))])
    r = np.linalg.norm(d, axis=1)
    d /= r[:, None]
    origins = np.repeat(o[None], len(pts), axis=0)
    return ProximityScan(stamp, origins, d, np.minimum(r, max_range), r < max_range, max_range)


def box_face(x0, x1, y, n=12):
    return np.column_stack([np.linspace(x0, x1, n), np.full(n, y)])


def test_two_objects_get_two_stable_ids():
    pool = MemoryPool(WS)
    for k in range(5):
        pool.add_proximity(scan_at(box_face(0.40, 0.44, 0.30), (0.42, 0.27), stamp=k))
        pool.add_proximity(scan_at(box_face(0.60, 0.64, 0.30), (0.62, 0.27), stamp=k))
    objs = pool.sorted_objects()
    assert [o.id for o in objs] == [1, 2]
    assert all(o.state == UNMODELLED for o in objs)
    assert abs(objs[0].centroid()[0] - 0.42) < 0.005 and abs(objs[1].centroid()[0] - 0.62) < 0.005


def test_parts_seen_apart_merge_when_bridged():
    pool = MemoryPool(WS)
    pool.add_proximity(scan_at(box_face(0.40, 0.41, 0.30, 3), (0.40, 0.27)))
    pool.add_proximity(scan_at(box_face(0.45, 0.46, 0.30, 3), (0.46, 0.27)))
    assert len(pool.objects) == 2
    pool.add_proximity(scan_at(box_face(0.41, 0.45, 0.30, 6), (0.43, 0.27)))
    assert len(pool.objects) == 1


def test_neighbours_a_few_mm_apart_stay_apart_under_the_extent_cap():
    # two 10 cm faces 4 mm apart (the generator's gap): the proximity rings cannot tell them
    # apart by distance, so without a cap the second joins the first, 24 cm wide
    faces = [box_face(0.40, 0.50, 0.30), box_face(0.504, 0.604, 0.30)]
    widths = {}
    for cap in (0.0, 0.16):
        pool = MemoryPool(WS, PoolConfig(max_object_extent_m=cap))
        for k, face in enumerate(faces):
            for half in (face[:6], face[6:]):
                pool.add_proximity(scan_at(half, (float(half[:, 0].mean()), 0.27), stamp=k))
        widths[cap] = sorted(float(np.ptp(o.footprint()[:, 0])) for o in pool.objects.values())
    assert len(widths[0.0]) == 1 and widths[0.0][0] > 0.2
    assert len(widths[0.16]) >= 2 and max(widths[0.16]) <= 0.16
    # a bridge between the capped parts is refused too: no merge wider than the cap
    pool.add_proximity(scan_at(box_face(0.49, 0.52, 0.30, 8), (0.505, 0.27), stamp=3))
    assert max(float(np.ptp(o.footprint()[:, 0])) for o in pool.objects.values()) <= 0.16


def test_rays_through_a_vanished_surface_carve_it():
    pool = MemoryPool(WS)
    pool.add_proximity(scan_at(box_face(0.48, 0.52, 0.30), (0.50, 0.27)))
    pool.add_proximity(scan_at(box_face(0.58, 0.62, 0.30), (0.60, 0.27)))
    assert len(pool.objects) == 2
    # the first face has gone: parallel rays along +y through it now end 4 cm further
    xs = np.linspace(0.48, 0.52, 21)
    n = len(xs)
    pool.add_proximity(ProximityScan(
        1.0, np.column_stack([xs, np.full(n, 0.295), np.full(n, 0.1)]),
        np.tile([0.0, 1.0, 0.0], (n, 1)), np.full(n, 0.045), np.ones(n, bool), 0.05))
    ys = sorted(round(float(o.centroid()[1]), 3) for o in pool.objects.values())
    assert ys == [0.30, 0.34]          # the 0.60 face stays, the 0.50 face moved to 0.34
    # a ray ending on the surface itself does not carve it
    pool.add_proximity(scan_at(box_face(0.58, 0.62, 0.30), (0.60, 0.27)))
    assert len(pool.objects) == 2


def test_rays_above_short_objects_neither_carve_nor_sweep_free():
    """A wrist-ring ray at 0.2 m passes over a 0.16 m box: it proves nothing below it."""
    core = PerceptionCore(WS)
    core.on_proximity(scan_at(box_face(0.48, 0.52, 0.30), (0.50, 0.27)))
    xs = np.linspace(0.48, 0.52, 21)
    n = len(xs)
    core.on_proximity(ProximityScan(
        1.0, np.column_stack([xs, np.full(n, 0.295), np.full(n, 0.20)]),
        np.tile([0.0, 1.0, 0.0], (n, 1)), np.full(n, 0.05), np.zeros(n, bool), 0.05))
    assert len(core.pool.objects) == 1 and len(core.pool.sorted_objects()[0].points) >= 10
    c, r, _ = WS.cells(np.array([[0.50, 0.32]]))
    assert core.grid_data()[r[0], c[0]] == UNSEEN


def test_walls_and_shelf_are_not_objects():
    pool = MemoryPool(WS)
    wall = np.column_stack([np.full(5, WS.min_x_m + 0.001), np.linspace(0.2, 0.25, 5)])
    pool.add_proximity(scan_at(wall, (WS.min_x_m + 0.03, 0.22)))
    down = ProximityScan(0.0, np.array([[0.5, 0.3, 0.03]]), np.array([[0.0, 0.0, -1.0]]),
                         np.array([0.03]), np.array([True]), 0.05)
    pool.add_proximity(down)
    assert len(pool.objects) == 0


def push_frames(pool_or_core, start_y, speeds, rate=240.0, face_y=0.30, x=0.5, force_fn=None):
    """EE pushing +y a face at face_y that moves with the EE after contact."""
    y = start_y
    t = 0.0
    out = []
    for v in speeds:
        y += v / rate
        t += 1 / rate
        ee = EeState(t, np.array([x, y, 0.1]), np.array([0.0, v, 0.0]))
        contacts = []
        if y >= face_y:
            force = force_fn(y - face_y, v) if force_fn else 5.0
            contacts = [ContactReading(3, np.array([x, y, 0.1]), np.array([0.0, -1.0, 0.0]),
                                       force)]
        frame = TactileFrame(t, contacts)
        if isinstance(pool_or_core, PerceptionCore):
            pool_or_core.on_ee(ee)
            out.append(pool_or_core.on_tactile(frame))
        else:
            out.append(pool_or_core.add_contacts(frame, ee))
    return out


def test_pushed_object_moves_and_gets_estimated():
    pool = MemoryPool(WS)
    pool.add_proximity(scan_at(box_face(0.48, 0.52, 0.30), (0.50, 0.27)))
    before = pool.sorted_objects()[0].centroid().copy()
    t = np.arange(720) / 240.0
    speeds = 0.02 + 0.015 * np.sin(2 * np.pi * t)
    theta = (120.0, 15.0, 3.0)
    push_frames(pool, 0.29, speeds,
                force_fn=lambda dx, v: theta[0] * dx + theta[1] * v + theta[2] * np.sign(v))
    obj = pool.sorted_objects()[0]
    assert len(pool.objects) == 1 and obj.id == 1
    moved = obj.centroid() - before
    pushed = 0.29 + speeds.sum() / 240.0 - 0.30
    assert abs(moved[1] - pushed) < 0.004 and abs(moved[0]) < 0.002
    np.testing.assert_allclose(obj.estimator.theta, theta, rtol=0.05)
    assert obj.state == MODELLED


def test_contact_chatter_at_the_nyquist_rate_is_averaged_out():
    """Force alternating +-6 N on successive frames (as the simulated contact did)."""
    pool = MemoryPool(WS)
    t = np.arange(960) / 240.0
    speeds = 0.02 + 0.015 * np.sin(2 * np.pi * t)
    theta = (120.0, 40.0, 3.0)
    flip = iter(np.tile([6.0, -6.0], 480))
    push_frames(pool, 0.29, speeds, force_fn=lambda dx, v: theta[0] * dx + theta[1] * v
                + theta[2] * np.sign(v) + next(flip))
    obj = pool.sorted_objects()[0]
    np.testing.assert_allclose(obj.estimator.theta, theta, rtol=0.10)
    assert obj.state == MODELLED


def test_contact_without_prior_hits_creates_an_estimating_object():
    pool = MemoryPool(WS)
    push_frames(pool, 0.2999, [0.02] * 10)
    objs = pool.sorted_objects()
    assert len(objs) == 1 and objs[0].state == ESTIMATING and objs[0].touched


def test_reference_kept_across_contact_loss():
    """Release and re-touch the same face: dx continues from the first touch, not from zero."""
    pool = MemoryPool(WS)
    push_frames(pool, 0.29, [0.02] * 240)                 # reaches y ~ 0.31
    obj = pool.sorted_objects()[0]
    pool.add_contacts(TactileFrame(1.0, []), EeState(1.0, np.zeros(3), np.zeros(3)))
    assert not pool.tracker.in_contact(obj.id)
    res = push_frames(pool, 0.309, [0.02] * 40)
    pairs = [r[0][1] for r in res if r and r[0][1] is not None]
    assert pairs and pairs[-1].dx_m > 0.009


def test_grid_marks_free_then_surface():
    core = PerceptionCore(WS)
    scan = scan_at(box_face(0.48, 0.52, 0.30, 20), (0.50, 0.27))
    core.on_proximity(scan)
    grid = core.grid_data()
    c, r, _ = WS.cells(np.array([[0.50, 0.30]]))
    assert grid[r[0], c[0]] == SURFACE
    c, r, _ = WS.cells(np.array([[0.50, 0.285]]))
    assert grid[r[0], c[0]] == FREE
    c, r, _ = WS.cells(np.array([[0.50, 0.50]]))
    assert grid[r[0], c[0]] == UNSEEN
    assert grid.shape == (100, 100) and grid.dtype == np.int8


def test_reset_empties_pool_and_grid():
    core = PerceptionCore(WS)
    core.on_proximity(scan_at(box_face(0.48, 0.52, 0.30), (0.50, 0.27)))
    core.reset()
    assert not core.pool.objects and (core.grid_data() == UNSEEN).all()


coords = st.floats(-2.0, 3.0, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(coords, coords, st.floats(0, 6.3), st.floats(0.0, 0.5)),
                min_size=1, max_size=40))
def test_rasteriser_never_writes_outside_and_only_known_values(rays):
    grid = ObservedGrid(WS)
    arr = np.array(rays)
    origins = np.column_stack([arr[:, 0], arr[:, 1], np.full(len(arr), 0.1)])
    dirs = np.column_stack([np.cos(arr[:, 2]), np.sin(arr[:, 2]), np.zeros(len(arr))])
    scan = ProximityScan(0.0, origins, dirs, arr[:, 3], arr[:, 3] < 0.5, 0.5)
    grid.add_scan(scan)
    out = grid.render(origins[:, :2] + dirs[:, :2] * arr[:, 3:4])
    assert out.shape == (WS.height, WS.width)
    assert set(np.unique(out)) <= {UNSEEN, FREE, SURFACE}
    # every free cell lies within max range of some ray origin (no wrap-around writes)
    rows, cols = np.nonzero(out == FREE)
    centres = np.column_stack([WS.min_x_m + (cols + 0.5) * WS.resolution_m,
                               WS.min_y_m + (rows + 0.5) * WS.resolution_m])
    if len(centres):
        d = np.linalg.norm(centres[:, None, :] - origins[None, :, :2], axis=2).min(axis=1)
        assert (d <= 0.5 + WS.resolution_m).all()
