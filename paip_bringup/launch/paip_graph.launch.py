"""The closed loop on a real ROS 2 install: ``ros2 launch paip_bringup paip_graph.launch.py``.

Starts the six nodes of the loop, each from its installed executable, all with the one graph
parameter file (the same file ``paip graph`` uses). Not runnable on the pip set-up (launch is
not on PyPI); there, ``paip graph`` does the same.
"""
import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

NODES = (
    ('paip_sim_bridge', 'sim_bridge'),
    ('paip_perception', 'tactile_estimator'),
    ('paip_mapping', 'cost_map'),
    ('paip_planner', 'interactive_planner'),
    ('paip_control', 'impedance_controller'),
    ('paip_bringup', 'episode_supervisor'),
)


def generate_launch_description():
    """One Node action per node of the loop, sharing the graph parameter file."""
    default_params = os.path.join(
        get_package_share_directory('paip_bringup'), 'config', 'paip_bringup.yaml')
    params = LaunchConfiguration('params_file')
    return LaunchDescription([
        DeclareLaunchArgument('params_file', default_value=default_params,
                              description='graph parameter file'),
        *[Node(package=package, executable=executable, name=executable, output='screen',
               parameters=[params]) for package, executable in NODES],
    ])
