"""paip compare: margins per condition and on average, as the paper states E4's."""
import json


from paip_bringup.compare import comparison, load_episodes, main, wilson_interval


def episode(condition, planner, seed, success, experiment='e4', catastrophic=False):
    return {'experiment': experiment, 'condition': condition, 'planner': planner,
            'seed': seed, 'success': success, 'catastrophic': catastrophic}


def write_lines(path, lines):
    path.mkdir(parents=True, exist_ok=True)
    (path / 'episodes.jsonl').write_text(''.join(json.dumps(x) + '\n' for x in lines))
    return path


def test_margins_per_condition_and_against_the_paper():
    lines = ([episode('objects_1', 'paip', s, True) for s in range(4)]
             + [episode('objects_1', 'simulation', s, s == 0) for s in range(4)]
             + [episode('objects_2', 'paip', s, s < 3) for s in range(4)]
             + [episode('objects_2', 'simulation', s, s < 3) for s in range(4)]
             + [episode('fixed_0.1', 'paip', 0, True), episode('fixed_0.1', 'model', 0, False)])
    report = comparison(lines)
    assert '| objects_1 | 4/4 | - | 1/4 | - | +75 |' in report
    assert '| objects_2 | 3/4 | - | 3/4 | - | +0 |' in report
    # (75 + 0) / 2 = 37.5 points, below the paper's 74.5
    assert ('objects_*: paip +37.5 points over simulation on average over 2 conditions '
            '(paper: 74.5; below it)') in report
    assert 'fixed_*: paip +100.0 points over model on average over 1 condition' in report
    assert 'paip above simulation in every condition: no' in report   # the tie at objects_2
    assert 'paip above model in every condition: yes' in report


def test_a_later_file_replaces_the_same_episode(tmp_path):
    first = write_lines(tmp_path / 'a', [episode('objects_1', 'paip', 0, False),
                                         episode('objects_1', 'model', 0, False)])
    second = write_lines(tmp_path / 'b', [episode('objects_1', 'paip', 0, True)])
    lines, replaced = load_episodes([first, second / 'episodes.jsonl'])
    assert replaced == 1
    assert '| objects_1 | 1/1 | 0/1 | +100 |' in comparison(lines)


def test_bad_input_is_a_clear_error(tmp_path, capsys):
    bad = tmp_path / 'bad.jsonl'
    bad.write_text('{"experiment": "e4"}\n')
    assert main([str(bad)]) == 2
    assert 'bad.jsonl:1: not an episode line' in capsys.readouterr().err
    only_baseline = write_lines(tmp_path / 'm', [episode('objects_1', 'model', 0, True)])
    assert main([str(only_baseline)]) == 2
    assert "no episodes of the reference planner 'paip'" in capsys.readouterr().err


def test_wilson_interval_brackets_the_rate_and_narrows_with_episodes():
    lo, hi = wilson_interval(22, 22)
    assert hi == 1.0 and 0.84 < lo < 0.86          # 22 of 22 still allows about 85 %
    assert wilson_interval(0, 0) == (0.0, 1.0)
    small, large = wilson_interval(3, 6), wilson_interval(300, 600)
    assert small[0] < 0.5 < small[1] and large[0] < 0.5 < large[1]
    assert large[1] - large[0] < small[1] - small[0]
