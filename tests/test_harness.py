"""The harness, the node runtime and the paip command, against real processes and real DDS."""
import os
import pathlib
import signal
import subprocess
import sys

from paip_bringup.testing import processes_naming, wait_while_running
from paip_msgs.msg import MotionIntent
import pytest

TALKER = pathlib.Path(__file__).parent / 'nodes' / 'intent_talker.py'
PAIP = pathlib.Path(__file__).resolve().parents[1] / 'bin' / 'paip'


def test_message_from_another_process_arrives(ros_graph):
    talker = ros_graph.start_script(TALKER, params={'reason': 'cross-process'})
    collector = ros_graph.subscribe(MotionIntent, '/paip/motion_intent')
    messages = collector.wait_for(count=3, timeout=20.0)
    assert all(m.reason == 'cross-process' for m in messages)
    assert all(m.mode == MotionIntent.PERCEPTION for m in messages)
    ids = [m.object_id for m in messages]
    assert ids == sorted(ids) and len(set(ids)) == len(ids)
    assert talker.returncode is None


@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM])
def test_node_stops_cleanly_on_signal(ros_graph, signum):
    talker = ros_graph.start_script(TALKER)
    ros_graph.subscribe(MotionIntent, '/paip/motion_intent').wait_for(timeout=20.0)
    assert talker.stop(signum) == 0, talker.output()[-3000:]
    assert 'Traceback' not in talker.output()


@pytest.mark.parametrize('value, expected', [
    ("'fast'", 'rate_hz'),   # wrong type
    ('5000.0', 'rate_hz'),   # out of range
])
def test_bad_parameter_is_refused_clearly(ros_graph, value, expected):
    talker = ros_graph.start_script(TALKER, ros_args=['-p', f'rate_hz:={value}'])
    assert talker.wait(timeout=20.0) == 2
    output = talker.output()
    assert 'Traceback' not in output
    assert f"parameter '{expected}' refused" in output
    assert 'Expected a float in [0.1, 1000.0]' in output


def test_paip_topic_echo_once_shows_a_message_of_another_process(ros_graph):
    ros_graph.start_script(TALKER, params={'reason': 'echoed'})
    ros_graph.wait_for_publishers('/paip/motion_intent', timeout=20.0)
    echo = subprocess.run([str(PAIP), 'topic', 'echo', '/paip/motion_intent', '--once'],
                          env=ros_graph.env, capture_output=True, text=True, timeout=60)
    assert echo.returncode == 0, echo.stderr
    assert 'reason: echoed' in echo.stdout
    assert 'frame_id: world' in echo.stdout
    assert echo.stdout.rstrip().endswith('---')


def test_paip_topic_echo_field_and_explicit_type(ros_graph):
    ros_graph.start_script(TALKER, params={'reason': 'field'})
    ros_graph.wait_for_publishers('/paip/motion_intent', timeout=20.0)
    echo = subprocess.run(
        [str(PAIP), 'topic', 'echo', '/paip/motion_intent', 'paip_msgs/msg/MotionIntent',
         '--once', '--field', 'target'],
        env=ros_graph.env, capture_output=True, text=True, timeout=60)
    assert echo.returncode == 0, echo.stderr
    assert echo.stdout.splitlines()[:3] == ['x: 0.5', 'y: 0.0', 'z: 0.0']


def test_paip_topic_list_hz_and_node_list(ros_graph):
    ros_graph.start_script(TALKER, params={'rate_hz': 50.0})
    ros_graph.wait_for_publishers('/paip/motion_intent', timeout=20.0)
    # Node names travel on ros_discovery_info, matched after the topic endpoints: on a loaded
    # 2-core machine the default 0.5 s discovery window can miss them, so give both lists 3 s.
    listing = subprocess.run([str(PAIP), 'topic', 'list', '-t', '--spin-time', '3'],
                             env=ros_graph.env,
                             capture_output=True, text=True, timeout=60)
    assert '/paip/motion_intent [paip_msgs/msg/MotionIntent]' in listing.stdout
    nodes = subprocess.run([str(PAIP), 'node', 'list', '--spin-time', '3'], env=ros_graph.env,
                           capture_output=True, text=True, timeout=60)
    assert '/intent_talker' in nodes.stdout.split()
    hz = subprocess.run([str(PAIP), 'topic', 'hz', '/paip/motion_intent', '--duration', '3.5'],
                        env=ros_graph.env, capture_output=True, text=True, timeout=60)
    rates = [float(line.split(':')[1]) for line in hz.stdout.splitlines()
             if line.startswith('average rate')]
    assert rates, hz.stdout + hz.stderr
    assert 40.0 < rates[-1] < 60.0


def test_paip_run_reports_a_missing_executable(ros_graph):
    result = subprocess.run([str(PAIP), 'run', 'paip_bringup', 'no_such_node'],
                            env=ros_graph.env, capture_output=True, text=True, timeout=60)
    assert result.returncode == 1
    assert "no executable 'no_such_node'" in result.stderr


def test_domains_are_isolated(ros_graph):
    """A talker in another domain must not reach this test's graph."""
    other_env = dict(ros_graph.env, ROS_DOMAIN_ID=str((ros_graph.domain_id + 50) % 200 + 1))
    stranger = subprocess.Popen([sys.executable, str(TALKER)], env=other_env,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        own = ros_graph.start_script(TALKER, params={'reason': 'own'})
        collector = ros_graph.subscribe(MotionIntent, '/paip/motion_intent')
        collector.wait_for(count=10, timeout=20.0)
        assert {m.reason for m in collector.messages} == {'own'}
        assert own.returncode is None
    finally:
        stranger.send_signal(signal.SIGINT)
        stranger.wait(timeout=10)


def test_paip_run_starts_an_installed_node(ros_graph):
    from rosgraph_msgs.msg import Clock
    from rclpy.qos import qos_profile_sensor_data

    bridge = ros_graph.start_command(
        [str(PAIP), 'run', 'paip_sim_bridge', 'sim_bridge', '--ros-args', '-p',
         'object_count:=1', '-p', 'proximity_rays:=32'], 'paip_run_sim_bridge')
    clock = ros_graph.subscribe(Clock, '/clock', qos_profile_sensor_data)
    ticks = clock.wait_for(count=5, timeout=60.0)
    assert ticks[-1].clock.sec * 10**9 + ticks[-1].clock.nanosec > 0
    assert bridge.stop(signal.SIGINT) == 0
    assert 'Traceback' not in bridge.output()


INNER_TEST = """
import pathlib
from paip_msgs.msg import MotionIntent

def test_talker_until_stopped(ros_graph):
    ros_graph.start_script({talker!r}, params={{'reason': 'inner'}})
    ros_graph.subscribe(MotionIntent, '/paip/motion_intent').wait_for(timeout=60.0)
    pathlib.Path({ready!r}).touch()
    ros_graph.wait_until(lambda: False, 300.0, 'SIGTERM from the outer test')
"""


def test_a_pytest_ended_by_sigterm_stops_the_nodes_its_tests_started(tmp_path):
    """SIGTERM unwinds through the ros_graph teardown (testing.pytest_configure)."""
    ready = tmp_path / 'ready'
    basetemp = tmp_path / 'inner'
    inner_test_dir = str(basetemp / 'test_talker_until_stopped0')   # the talker's params file
    (tmp_path / 'test_inner.py').write_text(INNER_TEST.format(talker=str(TALKER),
                                                              ready=str(ready)))
    inner = subprocess.Popen(
        [sys.executable, '-m', 'pytest', '-q', '-p', 'paip_bringup.testing', '-p',
         'no:cacheprovider', f'--basetemp={basetemp}', '--rootdir', str(tmp_path),
         str(tmp_path / 'test_inner.py')],
        cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    output = ''
    try:
        wait_while_running(ready.exists, 120.0, 'the inner test seeing its talker', inner)
        assert len(processes_naming(inner_test_dir)) == 1        # the talker
        inner.send_signal(signal.SIGTERM)
        output, _ = inner.communicate(timeout=60.0)
    finally:
        if inner.poll() is None:
            inner.kill()
        left = processes_naming(inner_test_dir)
        for pid in left:      # so that a failure here leaves no node to the tests after it
            os.kill(pid, signal.SIGKILL)
    assert 'KeyboardInterrupt' in output, output[-3000:]
    assert left == [], output[-3000:]
