"""IMU characterization: imu_characterizer over a window, writing a params file for the estimator.

    ros2 launch uav_attitude_est characterizer.launch.py window_start:=20.0 window_end:=60.0 \
        output_file:=/tmp/imu_characterization.yaml

Keep the vehicle at rest (or in steady hover) during the window; the file is written by
`ros2 service call /imu_characterizer/save std_srvs/srv/Trigger` and at shutdown, then
`ros2 launch uav_attitude_est estimator.launch.py params_file:=/tmp/imu_characterization.yaml`.
Needs a ROS 2 install (the `launch` packages are not on PyPI).
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue
from launch_ros.substitutions import FindPackageShare

PACKAGE = "uav_attitude_est"


def generate_launch_description() -> LaunchDescription:
    defaults = PathJoinSubstitution([FindPackageShare(PACKAGE), "config", "imu_characterizer.yaml"])
    overrides = {
        name: ParameterValue(LaunchConfiguration(name), value_type=kind)
        for name, kind in [
            ("window_start", float),
            ("window_end", float),
            ("window_reference", str),
            ("output_file", str),
            ("imu_frame", str),
        ]
    }
    return LaunchDescription(
        [
            DeclareLaunchArgument("window_start", default_value="0.0", description="s"),
            # ParameterValue(value_type=float) converts with float(): "inf", not YAML's ".inf"
            DeclareLaunchArgument("window_end", default_value="inf", description="s (inf: no end)"),
            DeclareLaunchArgument(
                "window_reference", default_value="first_message", choices=["first_message", "absolute"]
            ),
            DeclareLaunchArgument("output_file", default_value="imu_characterization.yaml"),
            DeclareLaunchArgument("imu_frame", default_value="flu", choices=["flu", "frd"]),
            DeclareLaunchArgument("imu_topic", default_value="/imu/data_raw"),
            Node(
                package=PACKAGE,
                executable="imu_characterizer",
                name="imu_characterizer",
                parameters=[defaults, overrides],
                remappings=[("imu/data_raw", LaunchConfiguration("imu_topic"))],
                output="screen",
            ),
        ]
    )
