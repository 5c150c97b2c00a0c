"""Launch the PAC2002 tire node.

    ros2 launch pac2002_ros pac2002.launch.py
    ros2 launch pac2002_ros pac2002.launch.py namespace:=/vehicle use_sim_time:=true \
        params_file:=/path/to/my_pac2002.yaml

Arguments: params_file (default: the installed config/pac2002.yaml), namespace (topics are
relative, so this places wheels/<name>/... under it), node_name, use_sim_time, log_level.
Only for `ros2 launch` in a full ROS install: imports launch / launch_ros, never imported by
the tests.
"""
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue
from launch_ros.substitutions import FindPackageShare


def generate_launch_description():
    args = [
        DeclareLaunchArgument(
            "params_file",
            default_value=PathJoinSubstitution([FindPackageShare("pac2002_ros"), "config",
                                                "pac2002.yaml"]),
            description="parameter YAML of the pac2002 node"),
        DeclareLaunchArgument("namespace", default_value="",
                              description="namespace of the node and its topics"),
        DeclareLaunchArgument("node_name", default_value="pac2002", description="node name"),
        DeclareLaunchArgument("use_sim_time", default_value="false",
                              description="use /clock (stamps drive the model either way)"),
        DeclareLaunchArgument("log_level", default_value="info",
                              description="debug, info, warn, error or fatal"),
    ]
    node = Node(
        package="pac2002_ros",
        executable="pac2002_node",
        name=LaunchConfiguration("node_name"),
        namespace=LaunchConfiguration("namespace"),
        parameters=[
            LaunchConfiguration("params_file"),
            {"use_sim_time": ParameterValue(LaunchConfiguration("use_sim_time"), value_type=bool)},
        ],
        arguments=["--ros-args", "--log-level", LaunchConfiguration("log_level")],
        output="screen",
        emulate_tty=True,
    )
    return LaunchDescription(args + [node])
