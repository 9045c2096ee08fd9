"""paip target-clearance: the straight-back push classes on hand-built cabinets."""
import json

import numpy as np

from paip_bringup.experiments import conditions
from paip_bringup.target_clearance import (ArmReach, cabinet_class, main, single_pushes_clear,
                                           target_class, two_pushes_clear)
from paip_sim_bridge.scenario import GeneratorConfig, ObjectSpec, Scenario, generate

WRIST_M = 0.055


def box(id_, x, y, depth=0.10, width=0.08):
    return ObjectSpec(id=id_, shape='box', xy=[x, y], yaw=0.0, dims=[width, depth, 0.15],
                      mass_kg=1.0, theta=[40.0, 10.0, 2.0])


def test_a_box_holding_the_target_against_the_back_wall_needs_a_sideways_push():
    # back wall at y = 0.60; the box's back face at 0.59: no room at all behind it
    cabinet = Scenario(objects=[box(1, 0.55, 0.54)], targets=[[0.55, 0.53, 0.1]])
    assert target_class(cabinet, np.array([0.55, 0.53]), WRIST_M) == 'wall'


def test_the_same_box_mid_shelf_clears_alone_but_not_with_a_box_behind():
    # target at the box's centre: 5 cm (half the depth) + the wrist's 5.5 cm = 10.5 cm of push
    alone = Scenario(objects=[box(1, 0.55, 0.30)], targets=[[0.55, 0.30, 0.1]])
    assert cabinet_class(alone, WRIST_M) == 'back'
    behind = Scenario(objects=[box(1, 0.55, 0.30), box(2, 0.55, 0.42)],
                      targets=[[0.55, 0.30, 0.1]])
    assert cabinet_class(behind, WRIST_M) == 'neighbour'


def test_a_wall_box_with_room_beside_it_clears_sideways_and_not_between_two_boxes():
    # against the back wall (no push back clears it), with the shelf free to its sides
    target = np.array([0.55, 0.53])
    alone = Scenario(objects=[box(1, 0.55, 0.54)], targets=[[0.55, 0.53, 0.1]])
    assert target_class(alone, target, WRIST_M) == 'wall'
    assert single_pushes_clear(alone, target, WRIST_M)
    # boxes tight on both sides and the back wall: only two objects moving together make room
    # (or a pull towards the entrance, which a push from the entrance side cannot do)
    boxed = Scenario(objects=[box(1, 0.55, 0.54), box(2, 0.465, 0.54), box(3, 0.635, 0.54)],
                     targets=[[0.55, 0.53, 0.1]])
    assert not single_pushes_clear(boxed, target, WRIST_M)


def forbidden_left_of(x_m: float) -> ArmReach:
    """A reach layer forbidding the wrist left of x_m (the arm's body on the left wall)."""
    lo, resolution_m = np.array([0.30, 0.05]), 0.005
    columns = lo[0] + (np.arange(110) + 0.5) * resolution_m
    return ArmReach(np.tile(columns < x_m, (110, 1)), lo, resolution_m)


def test_a_push_whose_start_the_arm_cannot_reach_does_not_count():
    # the box against the back wall with a neighbour tight on its left: only a push to the
    # right clears the target, started by a wrist at x 0.45, 6 cm left of the box
    target = np.array([0.55, 0.53])
    cabinet = Scenario(objects=[box(1, 0.55, 0.54), box(2, 0.465, 0.54)],
                       targets=[[0.55, 0.53, 0.1]])
    assert single_pushes_clear(cabinet, target, WRIST_M)
    assert single_pushes_clear(cabinet, target, WRIST_M, forbidden_left_of(0.40).allows)
    assert not single_pushes_clear(cabinet, target, WRIST_M, forbidden_left_of(0.47).allows)


def test_a_box_between_two_boxes_clears_once_a_neighbour_has_moved_aside():
    # the boxed cabinet above: pushing a side box outwards first leaves the middle box room
    target = np.array([0.55, 0.53])
    three = [box(1, 0.55, 0.54), box(2, 0.465, 0.54), box(3, 0.635, 0.54)]
    boxed = Scenario(objects=three, targets=[[0.55, 0.53, 0.1]])
    assert two_pushes_clear(boxed, target, WRIST_M)
    # every push of either plan starts right of x 0.40 (the middle box's right push from 0.45)
    lo, resolution_m = np.array([0.30, 0.05]), 0.005
    columns = lo[0] + (np.arange(110) + 0.5) * resolution_m
    right_forbidden = ArmReach(np.tile(columns > 0.40, (110, 1)), lo, resolution_m)
    assert not two_pushes_clear(boxed, target, WRIST_M, right_forbidden.allows)
    # side walls 5 mm from the outer boxes: no first push makes room
    narrow = Scenario(objects=three, targets=[[0.55, 0.53, 0.1]],
                      workspace_min_xy=[0.42, 0.05], workspace_max_xy=[0.68, 0.60])
    assert not two_pushes_clear(narrow, target, WRIST_M)


def test_the_worst_target_and_free_targets():
    cabinet = Scenario(objects=[box(1, 0.55, 0.54)],
                       targets=[[0.40, 0.20, 0.1], [0.55, 0.53, 0.1]])
    assert target_class(cabinet, np.array([0.40, 0.20]), WRIST_M) == 'free'
    assert cabinet_class(cabinet, WRIST_M) == 'wall'


def test_the_command_counts_successes_per_class(tmp_path, capsys):
    results = tmp_path / 'episodes.jsonl'
    results.write_text(json.dumps({'condition': 'objects_6', 'planner': 'paip', 'seed': 0,
                                   'success': False}) + '\n')
    assert main(['e3', '--seed', '0', '--episodes', '1', str(results)]) == 0
    out = capsys.readouterr().out
    assert '| objects_6 seed 0 |' in out              # the failed episode is listed
    assert 'no single push the arm can start clears' in out   # the arm's reach judged too
    counts = [line.split('|') for line in out.splitlines() if line.startswith('| ')
              and line.split('|')[1].strip() in ('wall', 'neighbour', 'back', 'free')]
    assert sum(int(c[2]) for c in counts) == 10       # one cabinet per E3 count, 6 to 15
    assert sum(int(c[3]) for c in counts) == 1        # one episode given
    assert 'two pushes do' not in out                 # the costly verdict only when asked


def test_occupied_placement_classes_fewer_cabinets_free():
    """The E4 cabinets again with every target put inside an object where one can hold it."""
    def classes(placement: str) -> list[str]:
        return [cabinet_class(generate(GeneratorConfig(seed=seed, **c.scenario)), WRIST_M)
                for c in conditions('e4', placement)[:6] for seed in range(6)]
    mixed, occupied = classes('mixed'), classes('occupied')
    assert all(c.scenario['target_placement'] == 'occupied'
               for c in conditions('e4', 'occupied'))
    assert occupied.count('free') < mixed.count('free')
