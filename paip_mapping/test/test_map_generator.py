"""Random cabinet maps and front-first partial observations."""
import numpy as np

from paip_mapping.map_generator import (map_rng, observe, random_batch, random_complete_map,
                                        random_sample)


def test_maps_are_reproducible_from_the_seed_and_streams_differ():
    a = random_batch(map_rng(5, 1), 3)
    b = random_batch(map_rng(5, 1), 3)
    c = random_batch(map_rng(5, 2), 3)
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
    assert not np.array_equal(a[1], c[1])


def test_maps_hold_one_to_fifteen_separate_objects():
    rng = map_rng(0, 1)
    counts = []
    for _ in range(60):
        labels = random_complete_map(rng)
        n = int(labels.max())
        counts.append(n)
        assert 1 <= n <= 15
        assert set(np.unique(labels)) == set(range(n + 1))
    assert max(counts) >= 10 and min(counts) <= 3


def test_observation_keeps_a_tenth_of_each_object_and_only_object_cells():
    rng = map_rng(1, 1)
    for _ in range(20):
        s = random_sample(rng)
        assert np.all(s.complete[s.observed > 0] == 1)
        for k in range(1, int(s.labels.max()) + 1):
            area = int((s.labels == k).sum())
            seen = int(((s.labels == k) & (s.observed > 0)).sum())
            assert abs(seen - max(1.0, 0.1 * area)) <= 0.5 + 1e-9


def test_observation_sees_the_face_towards_the_robot_first():
    labels = np.zeros((100, 100), dtype=np.int16)
    labels[40:60, 30:70] = 1            # a 20 x 40 box; the robot is at row 0
    observed = observe(labels, np.random.default_rng(0))
    rows = np.nonzero(observed)[0]
    assert rows.size == 80
    assert rows.max() <= 43             # the front band, not cells spread through the box
    assert np.isin(np.arange(30, 70), np.nonzero(observed)[1]).mean() > 0.9
