"""`paip experiment --resume`: a stopped run goes on with the episodes it still lacks."""
import json
import pathlib
import subprocess
import sys

from paip_bringup.recording import read_bag
import pytest

PAIP = pathlib.Path(__file__).resolve().parents[1] / 'bin' / 'paip'
# a 2 s sim-time budget: each episode is a real graph that times out quickly
BASE = ['experiment', 'e3', '--condition', 'objects_6', '--seed', '0', '--workers', '1',
        '--budget', '2']


def _paip(*args: str, timeout_s: float = 300.0) -> subprocess.CompletedProcess:
    return subprocess.run([str(PAIP), *args], capture_output=True, text=True, timeout=timeout_s)


def _lines(out: pathlib.Path) -> list[dict]:
    return [json.loads(t) for t in (out / 'episodes.jsonl').read_text().splitlines()]


def test_resume_runs_only_the_missing_episodes_and_refuses_other_settings(tmp_path):
    out = tmp_path / 'e3'
    first = _paip(*BASE, '--episodes', '1', '--out', str(out))
    assert first.returncode == 0, first.stderr[-2000:]
    [seed0] = _lines(out)
    assert seed0['seed'] == 0 and seed0['outcome'] == 'timeout'
    assert seed0['lockstep_timeouts'] >= 0 and seed0['lockstep_resyncs'] >= 0
    seed0_result = out / 'episodes' / 'objects_6-seed0' / 'episode.json'
    seed0_mtime = seed0_result.stat().st_mtime_ns

    # recording is no setting a resume compares: the new episode alone gets a bag
    resumed = _paip(*BASE, '--episodes', '2', '--resume', '--record', '--out', str(out))
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    lines = _lines(out)
    assert [line['seed'] for line in lines] == [0, 1]
    assert lines[0] == seed0                                  # kept, not run again
    assert seed0_result.stat().st_mtime_ns == seed0_mtime
    assert lines[1]['outcome'] == 'timeout' and lines[1]['sim_time_s'] >= 2.0
    assert not (out / 'episodes' / 'objects_6-seed0' / 'bag').exists()
    statuses = [msg for _, _, msg in read_bag(out / 'episodes' / 'objects_6-seed1' / 'bag',
                                               {'/paip/sim/episode'})]
    assert statuses, "the recorded episode's bag holds no episode status"
    # the bag scripts read an experiment's episode folder (bag and params.yaml) as it is
    picture = tmp_path / 'push_choice.png'
    choice = subprocess.run(
        [sys.executable, str(PAIP.parents[1] / 'scripts' / 'push_choice_of_bag.py'),
         str(out / 'episodes' / 'objects_6-seed1'), '--picture', str(picture)],
        capture_output=True, text=True, timeout=120)
    # a 2 s episode on a busy machine may end before the planner's first message: then the
    # script must say what the bag lacks instead of failing on it
    if choice.returncode == 0:
        assert 'end effector (' in choice.stdout and 'recover_jam: ' in choice.stdout
        assert picture.stat().st_size > 0
    else:
        assert 'nothing on /paip/' in choice.stderr, choice.stderr[-2000:]
        assert 'Traceback' not in choice.stderr
    assert '| objects_6 | paip | 2 |' in (out / 'summary.md').read_text()

    other = _paip(*BASE, '--episodes', '3', '--budget', '3', '--resume', '--out', str(out))
    assert other.returncode == 2
    assert 'budget_s: 2.0 there, 3.0 now' in other.stderr
    assert len(_lines(out)) == 2 and not (out / 'episodes' / 'objects_6-seed2').exists()


def test_resumable_lines_drop_errors_and_cut_lines_and_refuse_an_unrecorded_folder(tmp_path,
                                                                                   capsys):
    from paip_bringup.experiments import resumable_lines

    settings = {'experiment': 'e3', 'budget_s': 2.0}
    assert resumable_lines(tmp_path / 'never_run', settings) == []     # a resume is a start
    (tmp_path / 'episodes.jsonl').write_text(
        json.dumps({'condition': 'objects_6', 'seed': 0, 'outcome': 'timeout'}) + '\n'
        + json.dumps({'condition': 'objects_6', 'seed': 1, 'outcome': 'error: hung'}) + '\n'
        + '{"condition": "objects_6", "se')                             # cut by a kill
    with pytest.raises(ValueError, match='experiment.json is missing'):
        resumable_lines(tmp_path, settings)
    (tmp_path / 'experiment.json').write_text(json.dumps(settings))
    assert [line['seed'] for line in resumable_lines(tmp_path, settings)] == [0]
    assert 'episodes.jsonl:3 is not a JSON line' in capsys.readouterr().err


def test_a_missing_params_file_is_refused_before_anything_runs(tmp_path, capsys):
    from paip_bringup.experiments import main

    with pytest.raises(SystemExit) as exit_info:
        main(['e3', '--params-file', str(tmp_path / 'none.yaml'), '--out', str(tmp_path / 'o')])
    assert exit_info.value.code == 2
    assert 'no such file' in capsys.readouterr().err
    assert not (tmp_path / 'o').exists()


def test_the_summary_counts_episodes_out_of_step_and_reads_older_lines():
    from paip_bringup.experiments import summary_table

    line = {'condition': 'objects_6', 'planner': 'paip', 'success': True,
            'catastrophic': False, 'sim_time_s': 10.0, 'replan_hz': 50.0}
    lines = [dict(line, lockstep_timeouts=0, lockstep_resyncs=0),
             dict(line, lockstep_timeouts=2, lockstep_resyncs=0),
             dict(line, lockstep_timeouts=0, lockstep_resyncs=1),
             line]                                   # written before the counts existed
    table = summary_table(lines)
    assert '| out of step |' in table.splitlines()[0]
    assert table.splitlines()[2] == '| objects_6 | paip | 4 | 100.0% | 0 | 10.0 | 50.0 | 2 |'
