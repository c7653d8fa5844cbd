"""Where IMU series come from and go to: rosbags I/O (`bags`), the ground-truth description of a bag
(`groundtruth`), dataset importers (`importers`: one module per format behind one registry), params files,
outputs written whole (`outputs`).

Layer rule (test/test_layers.py): may import `core`; rosbags, mcap and pyyaml; no rclpy, no matplotlib.
"""
