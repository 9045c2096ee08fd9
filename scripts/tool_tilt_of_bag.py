"""The tool's tilt about world x over a recorded episode, from its bag's /joint_states.

Usage: python scripts/tool_tilt_of_bag.py BAG [--every-s 0.5]   (after `source env.sh`)
Prints `sim_time_s:tilt_deg` pairs, to see when `tool_tilt_trigger: contact_ahead` tilted the
tool and when it came down again.
"""
import argparse

import numpy as np
from paip_bringup.recording import read_bag
from paip_control.impedance import tool_tilt_of
from paip_control.kinematics import ArmModel
from paip_sim_bridge.arm import ROBOT_BASE_XYZ


def main() -> None:
    """Read the bag and print one row every --every-s of sim time."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('bag')
    parser.add_argument('--every-s', type=float, default=0.5, help='sim seconds between rows')
    args = parser.parse_args()
    model = ArmModel(base_xyz=ROBOT_BASE_XYZ)
    last_s, rows = -np.inf, []
    for _, _, msg in read_bag(args.bag, {'/joint_states'}):
        t_s = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
        if t_s - last_s >= args.every_s:
            last_s = t_s
            tilt_rad = tool_tilt_of(model.pose(np.asarray(msg.position))[1])
            rows.append(f'{t_s:.1f}:{np.degrees(tilt_rad):.1f}')
    print(' '.join(rows))


if __name__ == '__main__':
    main()
