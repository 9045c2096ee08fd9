"""Scenario generator: determinism, file round trips, validity of what it generates."""
import json
import pathlib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from paip_sim_bridge import scenario as sc

FIG8 = pathlib.Path(__file__).resolve().parents[1] / 'scenarios' / 'fig8_cabinet.yaml'


def make(seed: int, **kw) -> sc.Scenario:
    return sc.generate(sc.GeneratorConfig(seed=seed, **kw))


def test_same_seed_same_scenario_byte_for_byte():
    a, b = make(42, object_count=12, target_count=3), make(42, object_count=12, target_count=3)
    assert a.to_yaml() == b.to_yaml()
    assert a.to_json() == b.to_json()
    assert make(43, object_count=12).to_yaml() != a.to_yaml()


@pytest.mark.parametrize('suffix', ['.yaml', '.json'])
def test_file_round_trip_is_exact(tmp_path, suffix):
    original = make(7, object_count=15, fixed_probability=0.3, target_count=2)
    path = tmp_path / f'cabinet{suffix}'
    original.save(path)
    loaded = sc.load(path)
    assert loaded == original
    assert loaded.to_yaml() == original.to_yaml()
    if suffix == '.json':
        assert json.loads(path.read_text())['objects'][0]['shape'] in sc.SHAPES


def test_fig8_cabinet_file_loads_with_its_story():
    cabinet = sc.load(FIG8)
    water, plastic = cabinet.objects[0], cabinet.objects[1]
    assert not water.operable() and water.operational_cost() == 1.0
    assert plastic.operable() and plastic.operational_cost() < 0.2
    assert len(cabinet.targets) == 1


def test_hand_written_defaults_and_refusals():
    fixed = sc.Scenario.from_dict({'objects': [{'shape': 'box', 'xy': [0.5, 0.3],
                                                'dims': [0.05, 0.05, 0.2], 'fixed': True}],
                                   'targets': [[0.6, 0.4, 0.1]]})
    assert fixed.objects[0].theta == list(sc.THETA_MAX) and not fixed.objects[0].operable()
    bad = [
        {'objects': [{'shape': 'sphere', 'xy': [0.5, 0.3], 'dims': [0.05],
                      'theta': [1, 1, 1]}], 'targets': [[0.6, 0.4, 0.1]]},
        {'objects': [], 'targets': []},
        {'objects': [], 'targets': [[0.6, 0.4]]},
        {'objects': [{'shape': 'box', 'xy': [0.5, 0.3], 'dims': [0.05, 0.05],
                      'theta': [1, 1, 1]}], 'targets': [[0.6, 0.4, 0.1]]},
        {'objects': [{'shape': 'box', 'xy': [0.5, float('nan')], 'dims': [0.05, 0.05, 0.2],
                      'theta': [1, 1, 1]}], 'targets': [[0.6, 0.4, 0.1]]},
        {'colour': 'red', 'targets': [[0.6, 0.4, 0.1]]},
    ]
    for data in bad:
        with pytest.raises(sc.ScenarioError):
            sc.Scenario.from_dict(data)


def test_generator_refuses_out_of_range_requests():
    for kw in ({'object_count': 0}, {'object_count': 16}, {'target_count': 4},
               {'fixed_probability': 1.5}, {'shapes': ('sphere',)},
               {'target_placement': 'inside'}):
        with pytest.raises(sc.ScenarioError):
            make(1, **kw)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), count=st.integers(1, 15),
       fixed=st.sampled_from([0.0, 0.3, 1.0]), targets=st.integers(1, 3),
       fill=st.sampled_from([0.0, 0.4, 0.95]), placement=st.sampled_from(sc.TARGET_PLACEMENTS))
def test_generated_scenarios_are_buildable(seed, count, fixed, targets, fill, placement):
    s = make(seed, object_count=count, fixed_probability=fixed, target_count=targets,
             fill_ratio=fill, target_placement=placement)
    lo, hi = np.asarray(s.workspace_min_xy), np.asarray(s.workspace_max_xy)
    keepout = np.asarray(sc.HOME_KEEPOUT)
    polys = [o.footprint() for o in s.objects]
    assert len(s.objects) == count and len(s.targets) == targets
    for i, (o, poly) in enumerate(zip(s.objects, polys)):
        assert np.all(poly >= lo) and np.all(poly <= hi)
        assert not sc.convex_overlap(poly, keepout)
        assert sc.MIN_HEIGHT_M <= o.height_m <= sc.MAX_HEIGHT_M
        assert o.fixed or o.mass_kg >= 2.0 * o.theta[1] * sc.PHYSICS_DT_S
        for other in polys[i + 1:]:
            assert not sc.convex_overlap(poly, other)
    for i, t in enumerate(s.targets):
        assert t[2] == pytest.approx(0.10)
        assert all(np.linalg.norm(np.subtract(t[:2], u[:2])) > 0.05 for u in s.targets[i + 1:])
        for o, poly in zip(s.objects, polys):
            if not o.operable():
                assert not sc.point_in_convex(np.asarray(t[:2]), poly)


def test_theta_spans_operable_and_inoperable():
    objects = [o for seed in range(40) for o in make(seed, object_count=10).objects]
    movable = [o for o in objects if not o.fixed]
    operable = [o for o in movable if o.operable()]
    assert 0.5 < len(operable) / len(movable) < 0.85
    theta = np.array([o.theta for o in movable])
    for i, limit in enumerate(sc.THETA_MAX):
        assert np.any(theta[:, i] >= limit), f'no object inoperable through component {i}'
    assert any(o.fixed for o in objects)
    assert all(o.operational_cost() == 1.0 for o in objects if o.fixed)


def test_fill_ratio_reaches_dense_cabinets():
    default = make(3, object_count=8).achieved_fill_ratio()
    mixed = [make(seed, object_count=12, fill_ratio=0.38).achieved_fill_ratio()
             for seed in range(5)]
    boxes = make(3, object_count=12, fill_ratio=0.95, shapes=('box',)).achieved_fill_ratio()
    assert default < min(mixed)
    assert np.median(mixed) > 0.3 and boxes > 0.55


def test_inoperable_probability_changes_theta_only():
    """A seed's layout is the same at any inoperable_probability; at 0 all movable are operable."""
    mixed = make(9, object_count=12, inoperable_probability=0.3)
    operable = make(9, object_count=12, inoperable_probability=0.0)
    assert [o.xy for o in mixed.objects] == [o.xy for o in operable.objects]
    assert mixed.targets == operable.targets
    assert all(o.operable() for o in operable.objects if not o.fixed)
    assert not all(o.operable() for o in mixed.objects if not o.fixed)


def test_operable_objects_are_pushable_by_the_arm():
    """Operable theta stays inside the range the arm's 8 N stall bound and 10 N push allow."""
    movable = [o for seed in range(20) for o in make(seed, object_count=10,
                                                     inoperable_probability=0.0).objects
               if not o.fixed]
    theta = np.array([o.theta for o in movable])
    for i, (lo, hi) in enumerate(sc.OPERABLE_THETA_RANGE):
        assert lo <= theta[:, i].min() and theta[:, i].max() <= hi
    # the force to start a push at the 0.05 m/s approach speed stays below the 8 N stall bound
    assert np.max(theta[:, 2] + 0.05 * theta[:, 1]) < 8.0


def occupied_share(placement: str, object_count: int, seeds: range) -> float:
    """Share of the targets lying 1 cm deep inside an operable object."""
    inside = [any(sc.point_in_convex(np.asarray(t[:2]), o.footprint(), 0.01 - 1e-9)
                  for o in s.objects if o.operable())
              for seed in seeds
              for s in [make(seed, object_count=object_count, fixed_probability=0.0,
                             inoperable_probability=0.0, target_placement=placement)]
              for t in s.targets]
    return sum(inside) / len(inside)


def test_occupied_placement_puts_the_targets_inside_operable_objects():
    """'occupied' is the case of Fig. 6: no free target where an object reaches the window."""
    assert occupied_share('occupied', 10, range(40)) == 1.0
    # with few objects the window is often empty; 'mixed' leaves about half the targets free
    assert occupied_share('occupied', 3, range(40)) > occupied_share('mixed', 3, range(40)) + 0.3
    assert occupied_share('mixed', 10, range(40)) < 0.75


def test_covered_placement_moves_an_object_over_a_target_the_window_leaves_free():
    """'covered' needs a push for every target, also where 'occupied' finds no host."""
    for count in (1, 2, 3):
        assert occupied_share('covered', count, range(30)) == 1.0
    assert occupied_share('occupied', 1, range(30)) < 0.9   # the case 'covered' is for
    moved = 0
    for seed in range(30):
        occupied = make(seed, object_count=1, fixed_probability=0.0, target_placement='occupied')
        covered = make(seed, object_count=1, fixed_probability=0.0, target_placement='covered')
        if covered.objects == occupied.objects:
            assert covered.targets == occupied.targets   # a host was there: nothing moves
            continue
        moved += 1
        (obj,) = covered.objects
        assert obj.theta == occupied.objects[0].theta and obj.dims == occupied.objects[0].dims
    assert moved > 0
    # with more objects the moved one still keeps the generator's gaps and walls
    for seed in range(30):
        s = make(seed, object_count=6, fixed_probability=0.1, target_count=3,
                 target_placement='covered')
        polys = [o.footprint() for o in s.objects]
        assert not any(sc.convex_overlap(a, b, sc.OBJECT_GAP_M - 1e-6)
                       for i, a in enumerate(polys) for b in polys[i + 1:])
        lo, hi = np.asarray(s.workspace_min_xy), np.asarray(s.workspace_max_xy)
        assert all(np.all(p.min(0) >= lo) and np.all(p.max(0) <= hi) for p in polys)


def test_target_placement_changes_the_targets_only():
    """The same seed gives the same objects, so a placement is compared on the same layout."""
    mixed = make(11, object_count=9, fixed_probability=0.1, target_count=3)
    occupied = make(11, object_count=9, fixed_probability=0.1, target_count=3,
                    target_placement='occupied')
    assert mixed.objects == occupied.objects and mixed.targets != occupied.targets
    assert (mixed.target_placement, occupied.target_placement) == ('mixed', 'occupied')
