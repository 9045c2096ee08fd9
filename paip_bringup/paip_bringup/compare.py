"""``paip compare``: one planner against the others, per condition, from experiment results.

Reads any number of ``episodes.jsonl`` files (or the folders ``paip experiment --out`` wrote) and
prints a Markdown table: successes per planner and condition, the reference planner's margin over
each other planner in percentage points, the margin averaged over each group of conditions
(objects_*, fixed_*, targets_*), with the paper's margins beside the object-count group of E4
(section V-D: PaiP 74.5 points above the simulation-based and 87.4 above the model-based planner,
averaged over 1 to 6 objects), and whether the reference is above every other planner in every
condition. Totals carry a Wilson 95 % interval, because these samples are small.

Why a separate command: E4 runs one planner per call (the planners share nothing and a failed run
of one should not cost the others), and episodes of one planner are often added later with more
seeds; the comparison is then over every file given, one episode per (condition, planner, seed).
"""
from __future__ import annotations

import argparse
import json
import math
import pathlib
import sys
from collections import defaultdict

# Section V-D, Fig. 7a: PaiP's average margin (percentage points) over 1 to 6 objects.
PAPER_MARGINS_PTS = {('e4', 'objects', 'simulation'): 74.5, ('e4', 'objects', 'model'): 87.4}


EPISODE_KEY = ('experiment', 'condition', 'planner', 'seed')


def episode_lines(paths: list[pathlib.Path], key_fields: tuple[str, ...] = EPISODE_KEY):
    """Every episode line of the files (or of the ``episodes.jsonl`` in folders), in order.

    Yields (key, line), key the line's key_fields; a line without them or without ``success``
    raises ValueError naming the file and line.
    """
    for path in paths:
        file = path / 'episodes.jsonl' if path.is_dir() else path
        for number, text in enumerate(file.read_text().splitlines(), start=1):
            if not text.strip():
                continue
            try:
                line = json.loads(text)
                key = tuple(line[name] for name in key_fields)
                bool(line['success'])
            except (json.JSONDecodeError, KeyError, TypeError) as error:
                raise ValueError(f'{file}:{number}: not an episode line ({error})') from None
            yield key, line


def load_episodes(paths: list[pathlib.Path]) -> tuple[list[dict], int]:
    """Every episode line of the files; a later file's line replaces an earlier one's.

    Returns the lines and how many were replaced (the same condition, planner and seed twice).
    """
    by_key: dict[tuple, dict] = {}
    replaced = 0
    for key, line in episode_lines(paths):
        replaced += key in by_key
        by_key[key] = line
    return list(by_key.values()), replaced


def wilson_interval(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """Wilson score interval of a success rate (fractions); (0, 1) for no episodes."""
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def condition_group(condition: str) -> str:
    """objects_3 -> objects: the variable a condition varies."""
    return condition.rsplit('_', 1)[0]


def success_table(lines: list[dict]) -> dict[str, dict[str, tuple[int, int]]]:
    """Successes and episodes per condition (first-seen order) and planner."""
    table: dict[str, dict[str, list[int]]] = defaultdict(lambda: defaultdict(lambda: [0, 0]))
    for line in lines:
        cell = table[line['condition']][line['planner']]
        cell[0] += bool(line['success'])
        cell[1] += 1
    return {c: {p: (s, n) for p, (s, n) in row.items()} for c, row in table.items()}


def rate(cell: tuple[int, int] | None) -> float | None:
    """Success rate in percent, None without episodes."""
    return None if not cell or cell[1] == 0 else 100.0 * cell[0] / cell[1]


def comparison(lines: list[dict], reference: str = 'paip') -> str:
    """The Markdown report (module docstring)."""
    if not lines:
        raise ValueError('no episodes to compare')
    experiments = sorted({line['experiment'] for line in lines})
    table = success_table(lines)
    planners = sorted({p for row in table.values() for p in row},
                      key=lambda p: (p != reference, p))
    if reference not in planners:
        raise ValueError(f"no episodes of the reference planner '{reference}'")
    others = [p for p in planners if p != reference]
    head = (['condition'] + [f'{p} (success)' for p in planners]
            + [f'{reference} - {p} (pts)' for p in others])
    rows = ['| ' + ' | '.join(head) + ' |', '|' + '---|' * len(head)]
    margins: dict[tuple[str, str], list[float]] = defaultdict(list)
    above_everywhere = {p: True for p in others}
    for condition, row in table.items():
        cells = [f'{row[p][0]}/{row[p][1]}' if p in row else '-' for p in planners]
        ref = rate(row.get(reference))
        for p in others:
            other = rate(row.get(p))
            if ref is None or other is None:
                cells.append('-')
                continue
            margins[(condition_group(condition), p)].append(ref - other)
            above_everywhere[p] &= ref > other
            cells.append(f'{ref - other:+.0f}')
        rows.append(f'| {condition} | ' + ' | '.join(cells) + ' |')
    rows.append('| all (Wilson 95 %) | ' + ' | '.join(
        _total(lines, p) for p in planners) + ' |' + ' |' * len(others))
    report = [f'Experiments: {", ".join(experiments)}; {len(lines)} episodes; reference '
              f'planner {reference}.', '', *rows, '']
    report += _margin_lines(margins, experiments, others, reference)
    report += [f'- {reference} above {p} in every condition: '
               f'{"yes" if above_everywhere[p] else "no"}' for p in others]
    return '\n'.join(report) + '\n'


def _total(lines: list[dict], planner: str) -> str:
    mine = [line for line in lines if line['planner'] == planner]
    successes = sum(bool(line['success']) for line in mine)
    lo, hi = wilson_interval(successes, len(mine))
    catastrophic = sum(bool(line.get('catastrophic')) for line in mine)
    return (f'{successes}/{len(mine)} ({100 * lo:.0f} to {100 * hi:.0f} %'
            f'{f", {catastrophic} catastrophic" if catastrophic else ""})')


def _margin_lines(margins: dict[tuple[str, str], list[float]], experiments: list[str],
                  others: list[str], reference: str) -> list[str]:
    out = []
    for group in sorted({g for g, _ in margins}):
        for p in others:
            values = margins.get((group, p))
            if not values:
                continue
            mean = sum(values) / len(values)
            paper = [PAPER_MARGINS_PTS[(e, group, p)] for e in experiments
                     if (e, group, p) in PAPER_MARGINS_PTS]
            versus = (f' (paper: {paper[0]:.1f}; {"at or above" if mean >= paper[0] else "below"}'
                      ' it)') if paper else ''
            out.append(f'- {group}_*: {reference} {mean:+.1f} points over {p} on average over '
                       f'{len(values)} condition{"s" if len(values) > 1 else ""}{versus}')
    return out


def main(argv: list[str] | None = None) -> int:
    """Print (and optionally write) the comparison of the given experiment results."""
    parser = argparse.ArgumentParser(prog='paip compare', description=__doc__.splitlines()[0])
    parser.add_argument('results', nargs='+', type=pathlib.Path,
                        help='episodes.jsonl files or the folders that hold them')
    parser.add_argument('--reference', default='paip', help='the planner compared (paip)')
    parser.add_argument('--out', type=pathlib.Path, help='also write the report here')
    args = parser.parse_args(argv)
    try:
        lines, replaced = load_episodes(args.results)
        report = comparison(lines, args.reference)
    except (OSError, ValueError) as error:
        print(f'paip compare: {error}', file=sys.stderr)
        return 2
    if replaced:
        report += (f'\n({replaced} episode(s) given twice: the later file\'s line was '
                   'kept)\n')
    sys.stdout.write(report)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(report)
    return 0


if __name__ == '__main__':
    sys.exit(main())
