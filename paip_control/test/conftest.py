"""Test-folder set-up: this folder's helper modules (control_sim, ros_helpers) importable.

(The installed paip_control itself is made importable by the workspace's conftest.py.)
"""
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
