"""The estimation core: the seed report's mathematics in numpy/scipy/numba, no ROS import."""
