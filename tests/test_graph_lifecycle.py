"""The whole graph as separate processes starts and stops without false alarms.

Each episode starts the bridge before the controller and ends when the supervisor exits; both
edges are part of the design, so neither may leave a warning in the nodes' logs: a user reads
a WARN as a fault, and one at every episode's edge hides the real ones.
"""
import json

import pytest

pytestmark = pytest.mark.integration


def test_a_separate_process_episode_leaves_no_start_or_stop_warnings(ros_graph, tmp_path):
    out = tmp_path / 'episode'
    run = ros_graph.start_executable(
        'paip_bringup', 'run_graph',
        args=['--object-count', '2', '--seed', '1', '--budget', '2', '--out', str(out)])
    returncode = run.wait(timeout=300.0)
    summary = json.loads((out / 'episode.json').read_text())
    # a 2 s budget rarely reaches the target: run_graph exits 1 then, 0 on success
    assert returncode == (0 if summary['success'] else 1), run.output()[-3000:]
    assert summary['sim_time_s'] >= 2.0
    bridge = (out / 'logs' / 'sim_bridge.log').read_text()
    controller = (out / 'logs' / 'impedance_controller.log').read_text()
    # the start: stepping with the hold before the controller's first command is by design
    # (an INFO at most, as the controller may also answer within the lockstep timeout)
    assert 'no command answered' not in bridge
    # the stop: every node gets Ctrl-C at once, so none waits on a stopped stream
    assert 'no joint states' not in controller
    assert '[WARN]' not in bridge + controller, (bridge + controller)[-3000:]
