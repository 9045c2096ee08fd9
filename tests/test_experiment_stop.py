"""Stopping `paip experiment` (SIGTERM, as a job runner or `kill` does) stops its nodes too."""
import pathlib
import signal
import subprocess

from paip_bringup.testing import processes_naming, wait_while_running

PAIP = pathlib.Path(__file__).resolve().parents[1] / 'bin' / 'paip'


def test_sigterm_stops_the_running_episode_s_nodes_and_starts_no_other(tmp_path):
    out = tmp_path / 'experiment'
    experiment = subprocess.Popen(
        [str(PAIP), 'experiment', 'e3', '--condition', 'objects_6', '--episodes', '2',
         '--workers', '1', '--budget', '60', '--out', str(out)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        bridge_log = out / 'episodes' / 'objects_6-seed0' / 'logs' / 'sim_bridge.log'
        wait_while_running(
            lambda: bridge_log.exists() and 'sim_bridge up' in bridge_log.read_text(),
            180.0, 'the first episode running', experiment)
        assert len(processes_naming(str(out / 'episodes'))) == 6   # the loop's six nodes
        experiment.send_signal(signal.SIGTERM)
        _, stderr = experiment.communicate(timeout=90.0)
    finally:
        if experiment.poll() is None:
            experiment.kill()
    assert experiment.returncode == 130, stderr[-2000:]
    assert 'stopped; 0 of 2 episodes' in stderr
    assert 'Traceback' not in stderr
    assert processes_naming(str(out / 'episodes')) == []
    assert not (out / 'episodes' / 'objects_6-seed1').exists()
