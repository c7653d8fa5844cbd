"""The ROS 2 nodes: thin rclpy adapters of the core, a node per file with its message handler beside it.

Layer rule (test/test_layers.py): may import `core`, of `data` only what needs no rosbags (`params_files`,
`topics`), and rclpy; no rosbags, no matplotlib.
"""
