"""Workspace-wide pytest configuration: the ROS graph harness for every package's tests."""
pytest_plugins = ['paip_bringup.testing']
