"""The installed `cost_map` node in a real graph: expected cells, and refusal of bad grids."""
import time

import numpy as np
import pytest
from nav_msgs.msg import OccupancyGrid
from paip_msgs.msg import InteractionObject, ObjectArray

from paip_mapping.cost_map_node import LATCHED
from paip_mapping.synthetic import DEFAULT_GEOMETRY, box_object, grid_msg, object_array

pytestmark = pytest.mark.integration
G = DEFAULT_GEOMETRY


def cells(msg):
    return np.frombuffer(msg.data, dtype=np.int8).reshape(msg.info.height, msg.info.width)


def xy(col, row):
    """World x, y of a cell corner."""
    return G.origin_x + col * G.resolution, G.origin_y + row * G.resolution


def scene():
    """A seen free band in front, two seen object faces, and their pool objects."""
    grid = np.full((G.height, G.width), -1, np.int8)
    grid[:15] = 0
    grid[30:32, 20:40] = 100            # front face of a movable box, D = 0.5
    grid[30:32, 60:75] = 100            # front face of a fixed object
    pool = object_array([
        box_object(1, xy(20, 30), xy(40, 40), (200.0, 200.0, 10.0)),
        box_object(2, xy(60, 30), xy(75, 40), (400.0, 400.0, 20.0), operable=False),
        box_object(3, xy(85, 80), xy(90, 85), (0.0, 0.0, 0.0),
                   state=InteractionObject.UNMODELLED),
    ])
    return grid, pool


def start(ros_graph):
    ros_graph.start_executable('paip_mapping', 'cost_map', params={'publish_rate_hz': 20.0})
    grids = ros_graph.publisher(OccupancyGrid, '/paip/observed_grid', LATCHED)
    pool = ros_graph.publisher(ObjectArray, '/paip/objects', LATCHED)
    maps = ros_graph.subscribe(OccupancyGrid, '/paip/cost_map', LATCHED)
    ros_graph.wait_for_subscribers('/paip/observed_grid', timeout=60.0)
    ros_graph.wait_for_subscribers('/paip/objects', timeout=30.0)
    return grids, pool, maps


def has_expected_cells(msg):
    """The scene's cost map once both the grid and the pool have been taken in."""
    c = cells(msg)
    return bool(np.all(c[:15] == 0)                  # seen free stays free
                and np.all(c[30:40, 20:40] == 50)    # box footprint at 1 + round(98 * 0.5)
                and np.all(c[30:40, 60:75] == 100)   # inoperable object
                and np.all(c[80:85, 85:90] == 50)    # unmodelled object: prior D 0.5
                and set(np.unique(c)) <= {0, 50, 100})


def test_node_publishes_the_expected_cost_map(ros_graph):
    grids, pool, maps = start(ros_graph)
    grid, objects = scene()
    pool.publish(objects)
    grids.publish(grid_msg(grid))
    msg = maps.wait_for(count=1, timeout=30.0, predicate=has_expected_cells)[-1]
    assert (msg.info.width, msg.info.height) == (G.width, G.height)
    assert msg.info.resolution == pytest.approx(G.resolution)
    assert msg.info.origin.position.x == pytest.approx(G.origin_x)
    assert msg.header.frame_id == 'world'
    assert has_expected_cells(msg)


_LAST_RESEND = {}


def resent(publisher, msg, every_s=0.25):
    """Publish msg again if every_s has passed since the last resend; always True."""
    now = time.monotonic()
    if now - _LAST_RESEND.get(id(msg), 0.0) >= every_s:
        publisher.publish(msg)
        _LAST_RESEND[id(msg)] = now
    return True


def test_bad_grids_are_refused_and_the_last_good_map_stays(ros_graph):
    grids, pool, maps = start(ros_graph)
    grid, objects = scene()
    pool.publish(objects)
    first = grid_msg(grid)
    first.header.stamp.sec = 10
    grids.publish(first)
    good = maps.wait_for(count=1, timeout=30.0, predicate=has_expected_cells)[-1]
    older = grid_msg(np.zeros_like(grid))
    older.header.stamp.sec, older.header.stamp.nanosec = 9, 500_000_000
    too_small = grid_msg(np.zeros((50, 50), np.int8))
    too_small.info.width = too_small.info.height = 50
    coarse = grid_msg(np.zeros_like(grid))
    coarse.info.resolution = 0.01
    short = grid_msg(np.zeros_like(grid))
    short.data = short.data[:-1]
    out_of_range = grid_msg(np.where(grid == 100, 120, 0).astype(np.int8))
    for bad in (too_small, coarse, short, out_of_range):
        bad.header.stamp.sec = 11
    node = ros_graph._processes[0]
    for bad, says in ((older, 'out of order'), (too_small, 'geometry 50x50'),
                      (coarse, 'res 0.010000'), (short, '9999 cells'),
                      (out_of_range, 'values outside -1..100')):
        # refusals of one kind are throttled (2 s): resend until this one is logged
        ros_graph.wait_until(lambda bad=bad, says=says: resent(grids, bad)
                             and says in node.output(), 30.0,
                             f'the refusal "{says}" in the node log')
        maps.clear()
        later = maps.wait_for(count=2, timeout=30.0)  # the timer keeps publishing
        assert all(bytes(m.data) == bytes(good.data) for m in later)
    assert node.returncode is None


def test_unreadable_weights_are_refused_with_one_clear_line(ros_graph, tmp_path):
    bad = tmp_path / 'bad.pt'
    bad.write_text('not weights')
    node = ros_graph.start_executable('paip_mapping', 'cost_map',
                                      params={'weights_file': str(bad)})
    assert node.wait(timeout=60.0) == 2
    assert "parameter 'weights_file' refused" in node.output()
    assert 'Traceback' not in node.output()
