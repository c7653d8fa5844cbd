"""Estimator pipeline: kf_estimator (and the inclinometer beside it, for comparison) on one IMU topic.

    ros2 launch uav_attitude_est estimator.launch.py mode:=batista imu_topic:=/imu/data_raw \
        params_file:=/path/to/imu_characterization.yaml

Without `params_file`, the package's `config/kf_estimator_<mode>.yaml` (defaults) is used. Without
`mode`, the params file's mode runs (batista if it has none): `params_file:=tuned.yaml` runs the mode
`tune` wrote there; `mode:=...` given overrides the file's.
Needs a ROS 2 install (the `launch` packages are not on PyPI).
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition, UnlessCondition
from launch.substitutions import (
    IfElseSubstitution,
    LaunchConfiguration,
    NotEqualsSubstitution,
    PathJoinSubstitution,
)
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare

PACKAGE = "uav_attitude_est"


def generate_launch_description() -> LaunchDescription:
    mode = LaunchConfiguration("mode")
    # mode given: it overrides the params file's; not given: the file's mode runs. A node's parameters
    # cannot be conditional: two kf_estimator actions, one of them started.
    mode_given = NotEqualsSubstitution(mode, "")
    imu_topic = LaunchConfiguration("imu_topic")
    use_sim_time = LaunchConfiguration("use_sim_time")
    # Jazzy's launch (3.4) takes no list inside PathJoinSubstitution: the file name is concatenated after it.
    config_mode = IfElseSubstitution(mode_given, mode, "batista")
    config = PathJoinSubstitution([FindPackageShare(PACKAGE), "config"])
    default_params = [config, "/kf_estimator_", config_mode, ".yaml"]
    params_file = LaunchConfiguration("params_file")
    remap = [("imu/data_raw", imu_topic)]
    # A namespace given makes launch key its parameters by the node's name, not `/**`: for rclpy a file's
    # `kf_estimator:` entry beats a `/**` one whatever their order, so an argument given must be keyed so too.
    estimator = {"package": PACKAGE, "executable": "kf_estimator", "name": "kf_estimator", "namespace": ""}
    return LaunchDescription(
        [
            DeclareLaunchArgument(
                "mode",
                default_value="",
                choices=["", "scalar", "augmented", "batista"],
                description="filter; empty (default): the params file's mode, batista if it has none",
            ),
            DeclareLaunchArgument("imu_topic", default_value="/imu/data_raw", description="sensor_msgs/Imu input"),
            DeclareLaunchArgument(
                "params_file",
                default_value=default_params,
                description="params file of both nodes (default: the package's config/kf_estimator_<mode>.yaml)",
            ),
            DeclareLaunchArgument("inclinometer", default_value="true", description="also run the inclinometer"),
            DeclareLaunchArgument("use_sim_time", default_value="false"),
            Node(
                **estimator,
                parameters=[params_file, {"mode": mode, "use_sim_time": use_sim_time}],
                remappings=remap,
                condition=IfCondition(mode_given),
                output="screen",
            ),
            Node(
                **estimator,
                parameters=[params_file, {"use_sim_time": use_sim_time}],
                remappings=remap,
                condition=UnlessCondition(mode_given),
                output="screen",
            ),
            Node(
                package=PACKAGE,
                executable="inclinometer",
                name="inclinometer",
                namespace="",
                parameters=[params_file, {"use_sim_time": use_sim_time}],
                remappings=remap,
                condition=IfCondition(LaunchConfiguration("inclinometer")),
                output="screen",
            ),
        ]
    )
