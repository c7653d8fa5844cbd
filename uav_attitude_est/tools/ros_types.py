"""rclpy message classes <-> ROS type names ('sensor_msgs/msg/Imu'), as bags store them."""

from __future__ import annotations

import importlib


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
