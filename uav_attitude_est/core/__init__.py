"""The estimation core: the seed report's mathematics in numpy/scipy/numba.

Layer rule (test/test_layers.py): imports numpy, scipy and numba only, nothing else of this package
but `core`; no rclpy, rosbags or matplotlib.
"""
