"""Offline analysis: runs of the core over IMU series (`runs`), errors against a reference
(`evaluation`), the seed report's figures (`report`).

Layer rule (test/test_layers.py): may import `core`, `data`, `sim`; no rclpy.
"""
