"""The ROS 2 nodes: thin rclpy adapters of the core, a node per file with its message handler beside it.

Layer rule (test/test_layers.py): may import `core`, of `data` only what needs no rosbags (`params_files`,
`topics`), and rclpy; no rosbags, no matplotlib.

In a node's own process (its executable, a launch file's, `python -m` of its module; `is_node_process`)
the garbage collector is off from here, before the node's imports (numpy, numba, rclpy: about 0.07 s
of CPU of collections during a warm start on a 2-core machine, BENCHMARKS.md "Session 9: warm
start"), until `runtime.run_node` has built the node and freezes what exists then (`gc.freeze`: never
scanned again). An executable may do that to its own process; anything else that imports this
package keeps its collector as it was.
"""

from __future__ import annotations

import gc
import sys
from pathlib import PurePath

EXECUTABLES = ("kf_estimator", "inclinometer", "imu_characterizer")  # setup.py's console scripts


def is_node_process(argv: list[str]) -> bool:
    """`argv` (sys.orig_argv: the interpreter's own) starts one of the package's nodes: its console
    script (`ros2 run`, a launch file) or `python -m uav_attitude_est.nodes.<node>`."""
    if "-m" in argv[1:-1]:
        return argv[argv.index("-m") + 1] in {f"{__name__}.{name}" for name in EXECUTABLES}
    scripts = [a for a in argv[1:] if not a.startswith("-")][:1] or argv[:1]  # python SCRIPT, or the script itself
    return PurePath(scripts[0]).name in EXECUTABLES


COLLECTOR_HELD = is_node_process(getattr(sys, "orig_argv", sys.argv)) and gc.isenabled()
if COLLECTOR_HELD:
    gc.disable()
