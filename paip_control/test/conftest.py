"""Test-folder set-up: this folder's helper module (control_sim) importable.

(The installed paip_control itself is made importable by the workspace's conftest.py.)
"""
import pathlib
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))


@pytest.fixture(scope='module')
def model():
    """The arm model with the bridge's base (a private PyBullet client), one per module."""
    from control_sim import BASE_XYZ
    from paip_control.kinematics import ArmModel
    arm = ArmModel(base_xyz=BASE_XYZ)
    yield arm
    arm.close()
