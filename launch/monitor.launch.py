"""Start the manipulability monitor node (uwarm_manip's `manipulability_monitor`).

    ros2 launch uwarm_manip monitor.launch.py namespace:=rov arm_file:=/path/to/arm.yaml
    ros2 launch uwarm_manip monitor.launch.py urdf:=arm.urdf.xacro \
        hydrodynamics_file:=arm_hydro.yaml

    ros2 launch uwarm_manip monitor.launch.py node_name:=left joint_states:=/left/joint_states

Arguments: arm_file, params_file, namespace, node_name, joint_states, urdf, hydrodynamics_file,
use_sim_time (see
`ros2 launch uwarm_manip monitor.launch.py --show-args` and docs/node.md). monitor.launch.xml is
the same launch description in the XML frontend. Needs launch_ros (a ROS 2 install) and, for
`urdf`, xacro.
"""
from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition, UnlessCondition
from launch.substitutions import (
    Command,
    IfElseSubstitution,
    LaunchConfiguration,
    NotEqualsSubstitution,
    PathJoinSubstitution,
)
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue
from launch_ros.substitutions import FindPackageShare

from launch import LaunchDescription


def monitor_node(parameters, condition):
    """The node with the params file first and `parameters` after it (later values win)."""
    return Node(package='uwarm_manip', executable='manipulability_monitor',
                name=LaunchConfiguration('node_name'), namespace=LaunchConfiguration('namespace'),
                parameters=[LaunchConfiguration('params_file'), parameters],
                remappings=[('joint_states', LaunchConfiguration('joint_states'))],
                output='screen', condition=condition)


def generate_launch_description():
    arm_file = LaunchConfiguration('arm_file')
    urdf = LaunchConfiguration('urdf')
    arm_file_given = NotEqualsSubstitution(arm_file, '')
    # '' (what the node reads as "no robot_description") unless urdf is given; xacro passes a
    # plain URDF through unchanged.
    description = IfElseSubstitution(NotEqualsSubstitution(urdf, ''),
                                     Command(['xacro ', urdf], on_stderr='warn'))
    parameters = {
        'robot_description': ParameterValue(description, value_type=str),
        'hydrodynamics_file': ParameterValue(LaunchConfiguration('hydrodynamics_file'),
                                             value_type=str),
        'use_sim_time': ParameterValue(LaunchConfiguration('use_sim_time'), value_type=bool),
    }
    return LaunchDescription([
        DeclareLaunchArgument(
            'arm_file', default_value='',
            description='arm file (YAML, D-H); empty: the params file\'s arm_file. A relative '
                        'path is looked up in the package share directory, then the working '
                        'directory. Not together with urdf'),
        DeclareLaunchArgument(
            'params_file',
            default_value=PathJoinSubstitution([FindPackageShare('uwarm_manip'), 'config',
                                                'monitor.yaml']),
            description='node parameters (YAML, keyed by node name or /**)'),
        DeclareLaunchArgument(
            'namespace', default_value='',
            description='namespace of the node and its topics (e.g. rov)'),
        DeclareLaunchArgument(
            'node_name', default_value='manipulability_monitor',
            description='name of the node (two monitors in one namespace need two names)'),
        DeclareLaunchArgument(
            'joint_states', default_value='joint_states',
            description='the JointState topic the node reads (remapped from joint_states; '
                        'relative names are in the namespace)'),
        DeclareLaunchArgument(
            'urdf', default_value='',
            description='URDF or xacro file of the arm, expanded with xacro into the '
                        'robot_description parameter; needs hydrodynamics_file'),
        DeclareLaunchArgument(
            'hydrodynamics_file', default_value='',
            description='hydrodynamics file (YAML) of the urdf arm: volumes, added mass, '
                        'drag cylinders, fluid'),
        DeclareLaunchArgument(
            'use_sim_time', default_value='false', choices=['true', 'false'],
            description='take the time from /clock (a simulator, or a bag played with its clock)'),
        # arm_file only when given, so that the params file's arm_file stands otherwise
        monitor_node({**parameters, 'arm_file': ParameterValue(arm_file, value_type=str)},
                     IfCondition(arm_file_given)),
        monitor_node(parameters, UnlessCondition(arm_file_given)),
    ])
