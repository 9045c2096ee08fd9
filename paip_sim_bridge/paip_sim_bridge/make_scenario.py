"""Write a generated cabinet scenario to YAML or JSON, as a start for a hand-written one.

    paip make-scenario --seed 3 --objects 10 --fixed-probability 0.2 --targets 2 --out cab.yaml

The file loads back with ``sim_bridge --ros-args -p scenario_file:=cab.yaml`` or the
/paip/sim/load_scenario service; the same options give the same file byte for byte.
"""
from __future__ import annotations

import argparse
import pathlib

from paip_sim_bridge.scenario import (DEFAULT_TARGET_PLACEMENT, INOPERABLE_PROBABILITY, SHAPES,
                                      TARGET_PLACEMENTS, GeneratorConfig, ScenarioError,
                                      generate)


def main(argv: list[str] | None = None) -> int:
    """Generate one scenario and save it (the suffix of --out picks YAML or JSON)."""
    parser = argparse.ArgumentParser(prog='paip make-scenario', description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--objects', type=int, default=6, help='1 to 15')
    parser.add_argument('--fixed-probability', type=float, default=0.1)
    parser.add_argument('--inoperable-probability', type=float,
                        default=INOPERABLE_PROBABILITY,
                        help='chance that a movable object is inoperable in one theta component')
    parser.add_argument('--targets', type=int, default=1, help='1 to 3')
    parser.add_argument('--target-placement', choices=TARGET_PLACEMENTS,
                        default=DEFAULT_TARGET_PLACEMENT,
                        help="'occupied': every target inside an operable object (Fig. 6)")
    parser.add_argument('--shapes', nargs='+', default=list(SHAPES), choices=SHAPES)
    parser.add_argument('--fill-ratio', type=float, default=0.0, help='0: default sizes')
    parser.add_argument('--out', type=pathlib.Path, required=True, help='.yaml or .json file')
    args = parser.parse_args(argv)
    try:
        scenario = generate(GeneratorConfig(
            seed=args.seed, object_count=args.objects, fixed_probability=args.fixed_probability,
            inoperable_probability=args.inoperable_probability,
            target_count=args.targets, shapes=tuple(args.shapes), fill_ratio=args.fill_ratio,
            target_placement=args.target_placement))
    except ScenarioError as error:
        parser.error(str(error))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    scenario.save(args.out)
    print(f'{args.out}: {len(scenario.objects)} objects, {len(scenario.targets)} targets, '
          f'fill {scenario.achieved_fill_ratio():.2f}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
