"""rclpy message classes <-> ROS type names ('sensor_msgs/msg/Imu'), as bags store them."""

from __future__ import annotations

import importlib

from rclpy.duration import Duration
from rclpy.qos import QoSProfile
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime


def type_name(msg_class: type) -> str:
    """'pkg/msg/Name' of an rclpy message class."""
    package = msg_class.__module__.split(".")[0]
    return f"{package}/msg/{msg_class.__name__}"


def message_class(name: str) -> type:
    """The rclpy message class of 'pkg/msg/Name'; ValueError saying what could not be imported."""
    parts = name.split("/")
    if len(parts) != 3 or parts[1] != "msg":
        raise ValueError(f"message type {name!r}: expected 'package/msg/Name'")
    package, _, cls = parts
    try:
        return getattr(importlib.import_module(f"{package}.msg"), cls)
    except (ImportError, AttributeError):
        raise ValueError(f"message type {name!r}: not available to rclpy (is package {package!r} installed?)") from None


def _time(duration: Duration) -> QosTime:
    sec, nsec = divmod(duration.nanoseconds, 1_000_000_000)
    return QosTime(sec, nsec)


def bag_qos(profile: QoSProfile) -> Qos:
    """A publisher's QoS profile as a bag stores it (rosbag2 metadata: offered_qos_profiles); the
    policy enums of rclpy and rosbags are both rmw's, so they convert by value."""
    return Qos(
        QosHistory(int(profile.history)),
        profile.depth,
        QosReliability(int(profile.reliability)),
        QosDurability(int(profile.durability)),
        _time(profile.deadline),
        _time(profile.lifespan),
        QosLiveliness(int(profile.liveliness)),
        _time(profile.liveliness_lease_duration),
        profile.avoid_ros_namespace_conventions,
    )
