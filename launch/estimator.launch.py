"""Estimator pipeline: kf_estimator (and the inclinometer beside it, for comparison) on one IMU topic.

    ros2 launch uav_attitude_est estimator.launch.py mode:=batista imu_topic:=/imu/data_raw \
        params_file:=/path/to/imu_characterization.yaml

Without `params_file`, the package's `config/kf_estimator_<mode>.yaml` (defaults) is used.
Needs a ROS 2 install (the `launch` packages are not on PyPI).
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare

PACKAGE = "uav_attitude_est"


def generate_launch_description() -> LaunchDescription:
    mode = LaunchConfiguration("mode")
    imu_topic = LaunchConfiguration("imu_topic")
    # Jazzy's launch (3.4) takes no list inside PathJoinSubstitution: the file name is concatenated after it.
    default_params = [PathJoinSubstitution([FindPackageShare(PACKAGE), "config"]), "/kf_estimator_", mode, ".yaml"]
    params_file = LaunchConfiguration("params_file")
    remap = [("imu/data_raw", imu_topic)]
    return LaunchDescription(
        [
            DeclareLaunchArgument("mode", default_value="batista", choices=["scalar", "augmented", "batista"]),
            DeclareLaunchArgument("imu_topic", default_value="/imu/data_raw", description="sensor_msgs/Imu input"),
            DeclareLaunchArgument("params_file", default_value=default_params, description="kf_estimator params"),
            DeclareLaunchArgument("inclinometer", default_value="true", description="also run the inclinometer"),
            DeclareLaunchArgument("use_sim_time", default_value="false"),
            Node(
                package=PACKAGE,
                executable="kf_estimator",
                name="kf_estimator",
                parameters=[params_file, {"mode": mode, "use_sim_time": LaunchConfiguration("use_sim_time")}],
                remappings=remap,
                output="screen",
            ),
            Node(
                package=PACKAGE,
                executable="inclinometer",
                name="inclinometer",
                parameters=[params_file, {"use_sim_time": LaunchConfiguration("use_sim_time")}],
                remappings=remap,
                condition=IfCondition(LaunchConfiguration("inclinometer")),
                output="screen",
            ),
        ]
    )
