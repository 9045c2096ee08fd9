"""The hand-made cabinet scenarios shipped with paip_control, and how to start the bridge on one.

The files live in paip_control/test/scenarios/ (the integration tests use them there) and are
installed to share/paip_control/scenarios/ for the benchmark.
"""
from __future__ import annotations

import pathlib

from ament_index_python.packages import get_package_share_directory


def scenario_path(name: str) -> pathlib.Path:
    """Installed path of one of this package's scenario files."""
    return pathlib.Path(get_package_share_directory('paip_control')) / 'scenarios' / name


def bridge_params(scenario_file: str | pathlib.Path, lockstep: bool = True) -> dict:
    """sim_bridge parameters: that scenario, lockstep (deterministic) or paced at real time."""
    return {'scenario_file': str(scenario_file), 'mode': 'lockstep' if lockstep else 'paced',
            'real_time_factor': 1.0}
