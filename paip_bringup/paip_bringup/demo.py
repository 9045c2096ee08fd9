"""``paip demo``: the cabinet of the paper's Fig. 8 (E5), headless, with a picture.

A water-filled bottle the arm cannot move (it must go around it), a plastic bottle it can push
aside, and a beverage to touch behind them. The episode is recorded to a rosbag2 bag; the picture
and the animation are drawn from that bag, exactly as ``paip picture`` would draw them later.
"""
from __future__ import annotations

import argparse
import os
import pathlib
import sys

from ament_index_python.packages import get_package_share_directory

from paip_bringup.episode import EpisodeSummary, ObjectReport
from paip_bringup.picture import load_trace, save_animation, save_picture
from paip_bringup.run_graph import add_episode_arguments, run_episode


def fig8_scenario_file() -> pathlib.Path:
    """The Fig. 8 cabinet, shipped with the bridge."""
    share = pathlib.Path(get_package_share_directory('paip_sim_bridge'))
    return share / 'scenarios' / 'fig8_cabinet.yaml'


def main(argv: list[str] | None = None) -> int:
    """Run the demo episode, print what happened, write the picture and the animation."""
    parser = argparse.ArgumentParser(prog='paip demo', description=__doc__.splitlines()[0])
    add_episode_arguments(parser)
    parser.add_argument('--out', type=pathlib.Path, default=pathlib.Path('out/demo'))
    parser.add_argument('--composed', action='store_true',
                        help='all nodes in one process (default: one process per node)')
    args = parser.parse_args(argv)
    out: pathlib.Path = args.out
    if (out / 'bag').exists():
        import shutil

        shutil.rmtree(out / 'bag')
    print(f'paip demo: the Fig. 8 cabinet, planner {args.planner}, results in {out}/',
          flush=True)
    summary = run_episode(args, out, record=True,
                          scenario={'scenario_file': str(fig8_scenario_file())},
                          composed=args.composed, env=dict(os.environ))
    report = EpisodeSummary(**{**summary, 'objects': [ObjectReport(**o)
                                                      for o in summary['objects']]})
    print(report.describe())
    trace = load_trace(out / 'bag')
    save_picture(trace, out / 'episode.png', title=f'PaiP demo (Fig. 8 cabinet): '
                 f'{report.outcome}')
    frames = save_animation(trace, out / 'episode.gif')
    print(f'picture: {out / "episode.png"}; animation: {out / "episode.gif"} ({frames} frames);'
          f' bag: {out / "bag"}')
    return 0 if report.success else 1


if __name__ == '__main__':
    sys.exit(main())
