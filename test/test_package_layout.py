"""The ament_python package as colcon builds it for `ros2 run`, its config files and launch files.

colcon (colcon-core, colcon-ros, colcon-python-setup-py from PyPI) builds the package into a
temporary folder; the test then finds the executables the way `ros2 run` does (ament index,
`<prefix>/lib/<package>/<executable>`) and starts one from the install space.
"""

from __future__ import annotations

import ast
import os
import re
import shutil
import subprocess
import sys
import time
from importlib.metadata import entry_points
from pathlib import Path

import pytest
from ros2_cli import colcon_install, install_env

from uav_attitude_est.core import api
from uav_attitude_est.tools.config_files import config_files

pytestmark = pytest.mark.ros

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = "uav_attitude_est"
NODES = ("kf_estimator", "inclinometer", "imu_characterizer")


@pytest.fixture(scope="module")
def install(tmp_path_factory) -> Path:
    return colcon_install(tmp_path_factory.mktemp("colcon"))


@pytest.mark.slow
def test_colcon_install_space_has_what_ros2_run_needs(install):
    prefix = install / PACKAGE
    assert (prefix / "share/ament_index/resource_index/packages" / PACKAGE).is_file()
    share = prefix / "share" / PACKAGE
    assert (share / "package.xml").is_file()
    assert sorted(p.name for p in (share / "config").iterdir()) == sorted(config_files())
    assert sorted(p.name for p in (share / "launch").iterdir()) == sorted(p.name for p in (ROOT / "launch").iterdir())
    for node in NODES:
        exe = prefix / "lib" / PACKAGE / node
        assert exe.is_file() and os.access(exe, os.X_OK), exe


@pytest.mark.slow
def test_installed_executable_found_like_ros2_run_starts_and_checks_parameters(install):
    env = install_env(install)
    assert str(install / PACKAGE) in env["AMENT_PREFIX_PATH"].split(os.pathsep)
    # ros2 run: package prefix from the ament index, then <prefix>/lib/<package>/<executable>
    lookup = f"from ament_index_python.packages import get_package_prefix; print(get_package_prefix('{PACKAGE}'))"
    found = subprocess.run([sys.executable, "-c", lookup], capture_output=True, text=True, env=env, check=True)
    exe = Path(found.stdout.strip()) / "lib" / PACKAGE / "kf_estimator"
    assert exe.is_file()
    result = subprocess.run(
        [str(exe), "--ros-args", "-p", "mode:=foo"], capture_output=True, text=True, env=env, timeout=60
    )
    assert result.returncode == 1
    assert "[kf_estimator] cannot start: parameter 'mode' = 'foo': must be one of" in result.stderr
    where = subprocess.run(
        [sys.executable, "-c", "import uav_attitude_est.nodes.kf_estimator as m; print(m.__file__)"],
        capture_output=True,
        text=True,
        env=env,
        cwd=install,
        check=True,
    )
    assert where.stdout.startswith(str(install)), where.stdout  # the installed copy, not the source tree


def test_package_xml_declares_format_3_and_rosdep_keys():
    text = (ROOT / "package.xml").read_text()
    assert '<package format="3">' in text and "<build_type>ament_python</build_type>" in text
    keys = set(re.findall(r"<(?:exec_|test_)?depend>([^<]+)</", text))
    for key in ["rclpy", "sensor_msgs", "geometry_msgs", "std_srvs", "python3-numpy", "python3-scipy", "python3-yaml"]:
        assert key in keys, key
    assert 'install_requires=["setuptools"]' in (ROOT / "setup.py").read_text()


def test_console_scripts():
    scripts = {e.name: e.value for e in entry_points(group="console_scripts") if e.value.startswith(f"{PACKAGE}.")}
    for node in NODES:
        assert scripts[node] == f"{PACKAGE}.nodes.{node}:main"
    assert scripts[PACKAGE] == f"{PACKAGE}.tools.cli:main"


def test_config_files_are_the_generated_defaults():
    for name, text in config_files().items():
        assert (ROOT / "config" / name).read_text() == text, (
            f"config/{name}: run python -m {PACKAGE}.tools.config_files"
        )


@pytest.mark.parametrize("name", ["estimator.launch.py", "characterizer.launch.py"])
def test_launch_files_parse_and_name_real_executables_and_files(name):
    """`launch` is not on PyPI: here the files are parsed, not run (they run on a ROS 2 install)."""
    tree = ast.parse((ROOT / "launch" / name).read_text())
    functions = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
    assert "generate_launch_description" in functions
    strings = {n.value for n in ast.walk(tree) if isinstance(n, ast.Constant) and isinstance(n.value, str)}
    calls = [n for n in ast.walk(tree) if isinstance(n, ast.Call) and getattr(n.func, "id", "") == "Node"]
    executables = [k.value.value for c in calls for k in c.keywords if k.arg == "executable"]
    assert executables and set(executables) <= set(NODES)
    for file in strings & {"imu_characterizer.yaml"}:
        assert (ROOT / "config" / file).is_file()
    try:
        from launch import LaunchDescription  # noqa: F401 - ROS's launch, only on a ROS install
    except ImportError:
        return
    namespace: dict = {}
    exec(compile(tree, name, "exec"), namespace)
    assert namespace["generate_launch_description"]().entities


def _imported_by_the_nodes(modules: tuple[str, ...]) -> list[str]:
    """Which of `modules` importing the three node modules pulls in (a fresh interpreter)."""
    code = (
        "import sys\n"
        + "".join(f"import {PACKAGE}.nodes.{node}\n" for node in NODES)
        + f"print(sorted(m for m in {modules!r} if m in sys.modules))"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return ast.literal_eval(result.stdout)


def test_nodes_do_not_need_rosbags_or_matplotlib():
    """rosbags has no rosdep key (README): only the bag tools may import it."""
    assert _imported_by_the_nodes(("rosbags", "matplotlib")) == []


def test_nodes_do_not_import_the_report_side_of_the_core():
    """Start-up: scipy.signal (the transfer functions of core/design.py, for the report) doubled the CPU
    time to a constructed node (1.25 s instead of 0.55 s); the nodes do not need it."""
    assert _imported_by_the_nodes(("scipy.signal", "uav_attitude_est.core.design")) == []


def test_numba_finds_blas_without_importing_scipy_linalg_and_scipy_linalg_still_works():
    """Start-up (core/jit.py `load_blas_module`): numba's BLAS check at its first call imported all of
    scipy.linalg, 0.2 s of a warm node start. Now the node's start path does not import scipy.linalg,
    numba still finds the real BLAS (its check passes, and a compiled np.dot gives the product), and
    scipy.linalg imported afterwards works, with the very module numba checked."""
    code = (
        "import sys\n"
        f"import {PACKAGE}.nodes.kf_estimator\n"
        "from numba.core.registry import cpu_target\n"
        "cpu_target.target_context.refresh()  # numba's contexts, as at the first call of the filter step\n"
        "from numba.np import arraymath\n"
        "print(arraymath._HAVE_BLAS, 'scipy.linalg' in sys.modules)\n"
        "import numba, numpy as np, scipy.linalg\n"
        "import scipy.linalg.cython_blas as blas\n"
        "print(blas is sys.modules['scipy.linalg.cython_blas'], scipy.linalg.solve([[2.0]], [4.0]).tolist())\n"
        "dot = numba.njit(lambda a, b: np.dot(a, b))\n"
        "print(dot(np.array([[1.0, 2.0], [3.0, 4.0]]), np.array([1.0, -1.0])).tolist())\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.splitlines() == ["True False", "True [2.0]", "[-1.0, -1.0]"]


def test_a_node_loads_message_type_support_without_ros_code_generator_and_it_still_works(tmp_path):
    """Start-up (nodes/ros_imports.py): the first type support import of a node (rclpy's parameter
    events) ran rosidl_generator_py's `__init__`, which imports ROS's message code generator and
    its parser (lark), 0.03-0.04 s of every start. A constructed kf_estimator has loaded its messages'
    type support (a message it publishes serializes) without them; the generator imports on use."""
    code = (
        "import sys\n"
        "import rclpy\n"
        f"from {PACKAGE}.nodes import kf_estimator\n"
        "from rclpy.serialization import serialize_message\n"
        "from geometry_msgs.msg import QuaternionStamped\n"
        "kf_estimator.KfEstimator._compile = lambda self, mode: None  # no filter needed here\n"
        "rclpy.init()\n"
        "node = kf_estimator.KfEstimator()\n"
        "print(sorted(m for m in sys.modules if m.startswith(('lark', 'rosidl_generator_py.generate'))))\n"
        "print(len(serialize_message(QuaternionStamped())))\n"
        "node.destroy_node()\n"
        "rclpy.shutdown()\n"
        "from rosidl_generator_py import generate_py, import_type_support\n"
        "print(generate_py.__module__, 'lark' in sys.modules, import_type_support.__module__)\n"
    )
    env = {**os.environ, "ROS_LOG_DIR": str(tmp_path), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env)
    assert run.stdout.splitlines() == [
        "[]",
        "52",  # CDR: header 4, stamp 8, frame_id "" 5 (length, NUL), padding to 8 bytes 3, quaternion 32
        "rosidl_generator_py.generate_py_impl True rosidl_generator_py.import_type_support_impl",
    ]


def test_numba_is_imported_without_coverage_unless_a_measurement_runs():
    """Start-up (core/jit.py): numba imports `coverage` whenever it is installed (colcon-core brings
    it), 0.04-0.08 s of every start, only to report compiled lines to a running measurement. A node
    start leaves it unimported and `import coverage` works afterwards; where coverage was imported
    first (a measurement), numba sees it as before."""
    pytest.importorskip("coverage")
    node_first = (
        "import sys\n"
        f"import {PACKAGE}.nodes.kf_estimator\n"
        "from numba.misc import coverage_support\n"
        "print('coverage' in sys.modules, coverage_support.coverage_available)\n"
        "import coverage\n"
        "print(coverage.Coverage.__name__)\n"
    )
    coverage_first = "import coverage\n" + node_first.replace("import coverage\n", "")
    runs = [
        subprocess.run([sys.executable, "-c", c], capture_output=True, text=True, check=True)
        for c in (node_first, coverage_first)
    ]
    assert runs[0].stdout.splitlines() == ["False False", "Coverage"]
    assert runs[1].stdout.splitlines() == ["True True", "Coverage"]


def test_a_node_process_runs_its_imports_without_the_garbage_collector_and_freezes_them():
    """Start-up (nodes/__init__.py): in a node's process (`python -m` of a node, its console script)
    the collector is off before numpy is imported, and once the node is built (runtime.run_node) what
    exists is frozen and the collector on again; any other process importing the nodes keeps it on."""
    node = (
        "import gc, sys\n"
        f"sys.orig_argv = [sys.executable, '-m', '{PACKAGE}.nodes.kf_estimator', '--ros-args']\n"
        f"import {PACKAGE}.nodes\n"
        "print('numpy' in sys.modules, gc.isenabled())\n"
        f"from {PACKAGE}.nodes import runtime\n"
        "runtime.release_collector()\n"
        "print(gc.isenabled(), gc.get_freeze_count() > 10000)\n"
    )
    library = f"import gc\nimport {PACKAGE}.nodes.runtime\nprint(gc.isenabled(), gc.get_freeze_count())\n"
    runs = [
        subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
        for code in (node, library)
    ]
    assert runs[0].stdout.splitlines() == ["False False", "True True"]
    assert runs[1].stdout.splitlines() == ["True 0"]
    from uav_attitude_est.nodes import is_node_process

    script = f"/opt/ros/lib/{PACKAGE}/inclinometer"  # what ros2 run and launch files start
    assert is_node_process(["/usr/bin/python3", script, "--ros-args", "-r", "__node:=tilt"])
    assert not is_node_process([sys.executable, "-m", "pytest", "-q"])
    assert not is_node_process([sys.executable, "-m", f"{PACKAGE}.nodes.kf_handler"])


def _python_with_numba_cache(code: str, cache: Path, cwd: Path | None = None) -> subprocess.CompletedProcess:
    """`python -c code` compiling for real (NUMBA_DISABLE_JIT unset) into the numba cache `cache`; in
    `cwd`, the package there is the one imported."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    env.pop("NUMBA_DISABLE_JIT", None)
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env, cwd=cwd)


# a start's first steps: what api.warm_up_in_child says it did, numba's cache hits and misses of the
# step in that process, the package's file (which tree)
_FIRST_START = (
    "from uav_attitude_est.core import api, modes\n"
    "print(api.warm_up_in_child('scalar'))\n"
    "stats = modes.get('scalar').run_batch.stats\n"
    "print(sum(stats.cache_hits.values()), sum(stats.cache_misses.values()))\n"
    "print(api.__file__)\n"
)


@pytest.fixture(scope="module")
def first_starts(tmp_path_factory) -> tuple[list[list[str]], Path, Path]:
    """Four starts into one numba cache, empty before the first: two of this tree, then two of a second
    tree of the same core (a copy beside it): their outputs (_FIRST_START), the cache, which then holds
    this tree's scalar step compiled by a child process (one compile shared by the tests here), and
    the second tree."""
    cache, tree = tmp_path_factory.mktemp("numba_cache"), tmp_path_factory.mktemp("second_tree")
    shutil.copytree(Path(api.__file__).parents[1], tree / PACKAGE, ignore=shutil.ignore_patterns("__pycache__"))
    runs = [_python_with_numba_cache(_FIRST_START, cache, cwd).stdout.splitlines() for cwd in (None, None, tree, tree)]
    return runs, cache, tree


@pytest.mark.slow
def test_first_start_compiles_in_a_child_process_and_loads_its_cache(first_starts):
    """Memory (core/api.py `warm_up_in_child`): numba's compiler keeps the memory it used, about 210 MB
    of a node that compiled its step at its first start after an install. The node's warm-up has a
    child process compile the step into an empty numba cache; the node's own process then loads it
    (a cache hit, no compilation of its own), and a later start loads it without a child. A second
    tree of the same core (a colcon install space beside its checkout) shares the cache folder, named
    after the core's hash, but not numba's entries, which are per source path: it compiles its own
    (it once found a marker of the first tree, said "loaded" and compiled in the node, 400 MB)."""
    runs, _, tree = first_starts
    compiled, loaded = "compiled in a child process, loaded from numba's cache", "loaded from numba's cache"
    assert [run[:2] for run in runs] == [[compiled, "1 0"], [loaded, "1 0"]] * 2
    assert [Path(run[2]).is_relative_to(tree) for run in runs] == [False, False, True, True]


# one run of the scalar step, sample by sample as the node feeds it, and what numba has loaded by then
_STEP_RUN = """
import hashlib, sys
import numpy as np
from uav_attitude_est.core import api, modes
f = api.make_filter("scalar")
rng = np.random.default_rng(9)
rows = []
for i in range(300):
    f.update(0.005 * i, rng.normal(0.0, 0.2, 3), rng.normal((0.0, 0.0, 9.8), 0.8))
    rows.append((f.roll, f.pitch, *f.gyro_bias, *f.quaternion, *f.tilt_covariance.ravel()))
contexts = "numba.np.arraymath" in sys.modules  # imported when numba builds its compiler contexts
print(contexts, sum(modes.get("scalar").run_batch.stats.cache_hits.values()))
print(hashlib.sha256(np.array(rows).tobytes()).hexdigest())
"""


@pytest.mark.slow
def test_a_warm_start_loads_the_step_without_numbas_compiler_contexts_and_gives_the_same_bits(first_starts):
    """Start-up (core/jit.py `load_cached`): numba's first call of a cached function built its typing
    and target contexts, a quarter of a warm node start's CPU. `api.warm_up` now loads the cached
    step without them (numba.np.arraymath, which building them imports, stays unimported), a cache
    hit as numba counts it, and the step then gives the very bits it gives through numba's own first
    call. A later compilation in that process builds the contexts as usual and works. The cache: one
    where a child process compiled the step (`first_starts`)."""
    _, cache, _ = first_starts
    numba_call = _python_with_numba_cache(_STEP_RUN, cache).stdout.splitlines()
    head = "from uav_attitude_est.core import api\napi.warm_up('scalar')\n"
    tail = "import numba\nprint(numba.njit(lambda x: 2 * x)(21), 'numba.np.arraymath' in sys.modules)\n"
    loaded = _python_with_numba_cache(head + _STEP_RUN + tail, cache).stdout.splitlines()
    assert numba_call[0] == "True 1"  # numba's own path: contexts built, then the cache hit
    assert loaded[0] == "False 1"
    assert loaded[1] == numba_call[1]
    assert loaded[2] == "42 True"


@pytest.mark.slow
def test_the_compiling_child_ends_with_the_node_that_started_it(tmp_path):
    """A node stopped during its first start's compile (Ctrl-C) must not leave its compiler running: the
    child ends with its parent (PR_SET_PDEATHSIG) instead of compiling on alone for tens of seconds."""
    code = (
        "import os, threading, time\n"
        "from pathlib import Path\n"
        "from uav_attitude_est.core import api\n"
        "threading.Thread(target=api.warm_up_in_child, args=('augmented',), daemon=True).start()\n"
        "time.sleep(2.0)\n"
        "stats = (p.read_text().rsplit(')', 1)[1].split() for p in Path('/proc').glob('[0-9]*/stat'))\n"
        "print([int(s[1]) for s in stats if int(s[1]) == os.getpid()] and 'compiling', flush=True)\n"
        "os._exit(0)\n"
    )
    before = {p.name for p in Path("/proc").glob("[0-9]*")}
    run = _python_with_numba_cache(code, tmp_path)
    assert run.stdout.strip() == "compiling"  # the child was there, compiling, when the parent exited
    deadline = time.monotonic() + 10.0
    while time.monotonic() < deadline:
        left = [p for p in Path("/proc").glob("[0-9]*") if p.name not in before and _is_compile_child(p, tmp_path)]
        if not left:
            break
        time.sleep(0.1)
    assert not left


def _is_compile_child(proc: Path, cache: Path) -> bool:
    """Whether `proc` is a compiling child of api.warm_up_in_child started with the numba cache `cache`
    (this test's: not another one compiling on the same machine meanwhile)."""
    try:
        ours = f"NUMBA_CACHE_DIR={cache}".encode() in (proc / "environ").read_bytes().split(b"\0")
        return ours and b"the compiling child of api.warm_up_in_child" in (proc / "cmdline").read_bytes()
    except OSError:
        return False
