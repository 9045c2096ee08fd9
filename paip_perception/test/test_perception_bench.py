"""`bench-perception` end to end on a few seeded objects (in-process SimBridge, real PyBullet)."""
import json

from paip_perception.bench_perception import main

KEYS = {'true_theta', 'estimated_theta', 'true_operable', 'estimated_operable', 'samples',
        'sim_time_to_converge_s'}


def test_bench_writes_one_line_per_object_and_a_summary(tmp_path):
    assert main(['--objects', '1', '--seed', '0', '--out', str(tmp_path)]) == 0
    lines = [json.loads(line) for line in (tmp_path / 'objects.jsonl').read_text().splitlines()]
    assert len(lines) == 1 and all(KEYS <= set(line) for line in lines)
    assert all(line['touched'] for line in lines)
    summary = json.loads((tmp_path / 'summary.json').read_text())
    assert summary['objects'] == 1 and 0.0 <= summary['operable_accuracy'] <= 1.0
    # the same seed gives the same objects
    again = tmp_path / 'again'
    assert main(['--objects', '1', '--seed', '0', '--out', str(again)]) == 0
    first = json.loads((again / 'objects.jsonl').read_text().splitlines()[0])
    assert first['true_theta'] == lines[0]['true_theta']
    assert first['estimated_theta'] == lines[0]['estimated_theta']
