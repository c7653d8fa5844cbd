"""Synthetic motion and sensor models; the seed's experiments as series and bags.

Layer rule (test/test_layers.py): may import `core` and `data`; no rclpy, no matplotlib.
"""
