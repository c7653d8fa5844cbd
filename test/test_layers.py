"""The layers of the package import only what their `__init__` allows (DESIGN: core / data / sim /
analysis / nodes / tools, each importing only the layers below it).

A layer's modules (subpackages included) are imported one after another in a fresh interpreter, and what
each import adds to `sys.modules` is checked: a forbidden import anywhere below a module (also an indirect
one) fails the test and names the module that first pulled it in. One interpreter per layer, not per
module: numba alone takes a second to import.
"""

from __future__ import annotations

import json
import pkgutil
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE_DIR = Path(__file__).resolve().parents[1] / "uav_attitude_est"

# layer -> (layers of this package it may import, third-party packages it must not import)
RULES = {
    "core": ((), ("rclpy", "rosbags", "matplotlib")),  # (numba itself imports yaml)
    "data": (("core",), ("rclpy", "matplotlib")),
    "sim": (("core", "data"), ("rclpy", "matplotlib")),
    "analysis": (("core", "data", "sim"), ("rclpy",)),
    # nodes: of data only params files and topic names (data.params_files, data.topics), never its rosbags side
    "nodes": (("core", "data"), ("rosbags", "matplotlib")),
}

PROBE = """
import importlib, json, sys
added = {}
for module in sys.argv[1:]:
    before = set(sys.modules)
    importlib.import_module(module)
    added[module] = sorted(set(sys.modules) - before)
print(json.dumps(added))
"""


def modules_of(layer: str) -> list[str]:
    package = f"uav_attitude_est.{layer}"
    return [m.name for m in pkgutil.walk_packages([str(PACKAGE_DIR / layer)], prefix=f"{package}.")]


def imports_by_module(modules: list[str]) -> dict[str, list[str]]:
    """What importing each module added to sys.modules, the modules imported in order in one interpreter."""
    probe = [sys.executable, "-c", PROBE, *modules]
    return json.loads(subprocess.run(probe, capture_output=True, text=True, check=True).stdout)


# the nodes need rclpy to be imported at all: that case is a `ros` test, the others `core`
@pytest.mark.slow
@pytest.mark.parametrize(
    "layer", [pytest.param(layer, marks=pytest.mark.ros if layer == "nodes" else pytest.mark.core) for layer in RULES]
)
def test_a_layer_imports_only_what_it_may(layer: str) -> None:
    allowed_layers, forbidden_packages = RULES[layer]
    for module, loaded in imports_by_module(modules_of(layer)).items():
        top = {name.split(".")[0] for name in loaded}
        assert not top & set(forbidden_packages), f"{module} imports {sorted(top & set(forbidden_packages))}"
        layers = {name.split(".")[1] for name in loaded if name.startswith("uav_attitude_est.")}
        bad = layers - {layer, *allowed_layers}
        assert not bad, f"{module} imports the layer(s) {sorted(bad)}"


@pytest.mark.core
def test_every_subpackage_has_a_rule_or_is_the_command_line() -> None:
    subpackages = {m.name for m in pkgutil.iter_modules([str(PACKAGE_DIR)]) if m.ispkg}
    assert subpackages == {*RULES, "tools"}
