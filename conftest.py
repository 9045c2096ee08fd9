"""Workspace-wide pytest configuration: the ROS graph harness for every package's tests.

pytest's importlib mode names a test module after its path (``paip_planner.test.test_x``) and,
for a parent that is not imported yet, registers the source folder (``/work/main/paip_planner``,
no ``__init__.py``) as an empty namespace package that hides the installed one. Importing the
installed packages first, here, makes it use the real ones.
"""
import importlib

pytest_plugins = ['paip_bringup.testing']

WORKSPACE_PACKAGES = ('paip_bringup', 'paip_sim_bridge', 'paip_perception', 'paip_mapping',
                      'paip_planner', 'paip_control')

for _package in WORKSPACE_PACKAGES:
    importlib.import_module(_package)
